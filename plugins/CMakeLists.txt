# Stage plugins shipped with cohandle, one folder per stage kind; every folder with a
# CMakeLists.txt is built.
file(GLOB COHANDLE_PLUGIN_FOLDERS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(folder ${COHANDLE_PLUGIN_FOLDERS})
  if(EXISTS ${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

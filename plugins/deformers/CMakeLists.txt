# Deformer plugins, one folder each.
file(GLOB COHANDLE_DEFORMER_FOLDERS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(folder ${COHANDLE_DEFORMER_FOLDERS})
  if(EXISTS ${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

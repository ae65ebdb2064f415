# Deformer plugins. Every subfolder with a CMakeLists.txt is one plugin; common/ holds the
# handle-to-vertex matching the plugins that work on the original mesh share (private to them).
set(COHANDLE_DEFORMER_COMMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/common/handle_vertices.cpp)
set(COHANDLE_DEFORMER_COMMON_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR})
file(GLOB COHANDLE_DEFORMER_FOLDERS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(folder ${COHANDLE_DEFORMER_FOLDERS})
  if(EXISTS ${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

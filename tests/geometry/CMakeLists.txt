# TetGen (Debian libtet1.5-dev), when present, checks that primitive volumes are valid TetGen input.
find_path(COHANDLE_TETGEN_INCLUDE tetgen.h)
find_library(COHANDLE_TETGEN_LIBRARY tet)
if(COHANDLE_TETGEN_INCLUDE AND COHANDLE_TETGEN_LIBRARY)
  target_include_directories(test_geometry PRIVATE ${COHANDLE_TETGEN_INCLUDE})
  target_link_libraries(test_geometry PRIVATE ${COHANDLE_TETGEN_LIBRARY})
  target_compile_definitions(test_geometry PRIVATE COHANDLE_TEST_HAVE_TETGEN=1)
endif()

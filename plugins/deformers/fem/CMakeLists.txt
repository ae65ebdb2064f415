# The fem deformer (YK14 §5). TetGen (libtet1.5-dev) meshes the volumes and CHOLMOD
# (libsuitesparse-dev, through Eigen's CholmodSupport) factorises the stiffness; both, and CGAL's
# self-intersection test that guards TetGen, are linked by this plugin only.
find_path(COHANDLE_TETGEN_INCLUDE tetgen.h)
find_library(COHANDLE_TETGEN_LIBRARY tet)
find_path(COHANDLE_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse)
find_library(COHANDLE_CHOLMOD_LIBRARY cholmod)
find_library(COHANDLE_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
if(NOT COHANDLE_TETGEN_INCLUDE OR NOT COHANDLE_TETGEN_LIBRARY)
  message(FATAL_ERROR "the fem deformer needs TetGen: apt-get install libtet1.5-dev")
endif()
if(NOT COHANDLE_CHOLMOD_INCLUDE OR NOT COHANDLE_CHOLMOD_LIBRARY)
  message(FATAL_ERROR "the fem deformer needs CHOLMOD: apt-get install libsuitesparse-dev")
endif()
cohandle_add_plugin(cohandle_plugin_fem
  SOURCES fem_plugin.cpp tet_mesh.cpp tet_locator.cpp vulnerability.cpp fem_stiffness.cpp outside_vertices.cpp
  LIBRARIES CGAL::CGAL ${COHANDLE_TETGEN_LIBRARY} ${COHANDLE_CHOLMOD_LIBRARY} ${COHANDLE_SUITESPARSECONFIG_LIBRARY}
  OUTPUT_NAME fem)
target_include_directories(cohandle_plugin_fem PRIVATE ${COHANDLE_TETGEN_INCLUDE} ${COHANDLE_CHOLMOD_INCLUDE})
target_compile_definitions(cohandle_plugin_fem PRIVATE TETLIBRARY)

# Benchmarks: each prints a readable table, then its figures as name=value lines.
file(GLOB COHANDLE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${COHANDLE_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE cohandle::core cohandle_build_paths)
  # Benchmarks may share the seeded problem generators of the tests (tests/<concept>/*.h).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # A benchmark finds the shared data, the source and the build tree through support/build_paths.h.
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
# The deformation benchmark runs the given-labels, primitive-fit and fem plugins, and compares with CGAL's
# Surface_mesh_deformation (linked by this benchmark only).
if(TARGET deformation_bench)
  target_link_libraries(deformation_bench PRIVATE CGAL::CGAL)
  add_dependencies(deformation_bench cohandle_plugin_fem cohandle_plugin_primitive_fit cohandle_plugin_given_labels)
endif()
# The editor benchmark talks to the editor's server over HTTP (cpp-httplib) and runs the plugins.
if(TARGET editor_bench)
  target_link_libraries(editor_bench PRIVATE PkgConfig::HTTPLIB)
  add_dependencies(editor_bench cohandle_plugin_fem cohandle_plugin_influence cohandle_plugin_lp
                   cohandle_plugin_primitive_fit cohandle_plugin_given_labels cohandle_plugin_constrained_mean_shift)
endif()
# The editing benchmark runs the analysis, lp and arap plugins on two generated families.
if(TARGET editing_bench)
  add_dependencies(editing_bench cohandle_plugin_given_labels cohandle_plugin_primitive_fit cohandle_plugin_constrained_mean_shift
    cohandle_plugin_lp cohandle_plugin_arap cohandle_plugin_influence)
endif()

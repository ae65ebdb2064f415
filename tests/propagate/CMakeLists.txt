# A test propagator plugin for the end-to-end pipeline tests, in its own folder so that a test
# can put it on the plugin search path; the tests also run the shipped segmenter, abstractor and
# clusterer through the cohandle command.
add_library(cohandle_test_plugin_propagator MODULE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/test_propagator.cpp)
target_link_libraries(cohandle_test_plugin_propagator PRIVATE cohandle::core)
set_target_properties(cohandle_test_plugin_propagator PROPERTIES
  PREFIX "lib"
  OUTPUT_NAME test-propagator
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/plugins/propagator)
add_dependencies(test_propagate cohandle_test_plugin_propagator cohandle_cli cohandle_plugin_given_labels
                 cohandle_plugin_primitive_fit cohandle_plugin_constrained_mean_shift)

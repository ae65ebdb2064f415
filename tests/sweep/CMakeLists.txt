# The end-to-end sweep tests make a stage fail on purpose with the test-good fixture plugin.
add_dependencies(test_sweep cohandle_test_plugin_good)

# The plugin under test is loaded from the build's plugin folder.
add_dependencies(test_abstractors cohandle_plugin_primitive_fit)
add_dependencies(test_abstractors cohandle_plugin_wrap_regions)

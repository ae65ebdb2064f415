# The plugins under test are loaded from the build's plugin folder.
add_dependencies(test_deformers cohandle_plugin_arap cohandle_plugin_influence cohandle_plugin_fem
  cohandle_plugin_primitive_fit)

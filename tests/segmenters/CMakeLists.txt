# The segmenter tests load the shipped plugins from the build's plugin folder.
add_dependencies(test_segmenters cohandle_plugin_components_creases cohandle_plugin_given_labels)

# The clusterer tests load the shipped plugins from the build's plugin folder; the default
# pipeline test runs the cohandle command with the segmenter and abstractor it names.
add_dependencies(test_clusterers cohandle_plugin_constrained_mean_shift cohandle_plugin_gmm cohandle_cli
                 cohandle_plugin_given_labels cohandle_plugin_primitive_fit)

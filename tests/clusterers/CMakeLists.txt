# The clusterer tests load the shipped plugins from the build's plugin folder; the end-to-end tests
# run the segmenter and abstractor first, and the default pipeline test runs the cohandle command.
add_dependencies(test_clusterers cohandle_plugin_constrained_mean_shift cohandle_plugin_gmm
                 cohandle_plugin_hausdorff_mean_shift cohandle_plugin_given_labels cohandle_plugin_primitive_fit
                 cohandle_cli)

# The clusterer tests load the shipped plugins from the build's plugin folder.
add_dependencies(test_clusterers cohandle_plugin_constrained_mean_shift cohandle_plugin_gmm)
# hausdorff-mean-shift runs end to end after the given-labels segmenter and primitive-fit abstractor.
add_dependencies(test_clusterers cohandle_plugin_hausdorff_mean_shift cohandle_plugin_given_labels
                 cohandle_plugin_primitive_fit)

# The clusterer tests load the shipped plugins from the build's plugin folder.
add_dependencies(test_clusterers cohandle_plugin_constrained_mean_shift cohandle_plugin_gmm)

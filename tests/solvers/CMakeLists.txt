# The solver tests load the shipped propagator plugins from the build's plugin folder.
add_dependencies(test_solvers cohandle_plugin_sqp cohandle_plugin_ceres cohandle_plugin_he_sun)

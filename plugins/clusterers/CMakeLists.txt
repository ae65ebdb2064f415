cohandle_add_plugin(cohandle_plugin_constrained_mean_shift SOURCES constrained_mean_shift.cpp
                    OUTPUT_NAME constrained-mean-shift)
cohandle_add_plugin(cohandle_plugin_gmm SOURCES gmm.cpp OUTPUT_NAME gmm)
cohandle_add_plugin(cohandle_plugin_hausdorff_mean_shift SOURCES hausdorff_mean_shift.cpp
                    OUTPUT_NAME hausdorff-mean-shift)

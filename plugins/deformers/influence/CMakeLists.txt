cohandle_add_plugin(cohandle_plugin_influence SOURCES influence_deformer.cpp ${COHANDLE_DEFORMER_COMMON_SOURCES}
                    OUTPUT_NAME influence)
target_include_directories(cohandle_plugin_influence PRIVATE ${COHANDLE_DEFORMER_COMMON_INCLUDE})

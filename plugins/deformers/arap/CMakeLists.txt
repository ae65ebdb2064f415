cohandle_add_plugin(cohandle_plugin_arap SOURCES arap_deformer.cpp ${COHANDLE_DEFORMER_COMMON_SOURCES}
                    OUTPUT_NAME arap)
target_include_directories(cohandle_plugin_arap PRIVATE ${COHANDLE_DEFORMER_COMMON_INCLUDE})

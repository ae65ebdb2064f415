# cohandle_add_plugin(NAME SOURCES...) builds a stage plugin as a loadable module
# into the plugin folder of the build tree (lib/cohandle/plugins) and installs it
# into the matching folder of the install tree.
function(cohandle_add_plugin name)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE cohandle::core)
  set_target_properties(${name} PROPERTIES
    PREFIX "libcohandle-"
    LIBRARY_OUTPUT_DIRECTORY ${COHANDLE_BUILD_PLUGIN_DIR})
  install(TARGETS ${name} LIBRARY DESTINATION ${COHANDLE_PLUGIN_SUBDIR})
endfunction()

# test_sdk installs this build into a scratch prefix, so everything installed must be built first.
get_property(cohandle_plugin_targets GLOBAL PROPERTY COHANDLE_PLUGIN_TARGETS)
add_dependencies(test_sdk cohandle_cli ${cohandle_plugin_targets})
target_compile_definitions(test_sdk PRIVATE
  COHANDLE_CMAKE_COMMAND="${CMAKE_COMMAND}"
  COHANDLE_INSTALL_INCLUDEDIR="${CMAKE_INSTALL_INCLUDEDIR}"
  COHANDLE_INSTALL_BINDIR="${CMAKE_INSTALL_BINDIR}"
  COHANDLE_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
  COHANDLE_PLUGIN_SUBDIR="${COHANDLE_PLUGIN_SUBDIR}"
  COHANDLE_PROJECT_VERSION="${PROJECT_VERSION}")

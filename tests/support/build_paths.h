#pragma once
// The absolute paths of this build, for tests and benchmarks (library cohandle_build_paths).
// They are defined in one generated source file (cmake/cohandle_build_paths.cmake), so that no
// other test object depends on the folder the project was cloned into.
namespace cohandle::build_paths {
extern const char* const shared_data_dir;   ///< the shared real data sets (CMake COHANDLE_SHARED_DATA_DIR)
extern const char* const source_dir;        ///< the source tree
extern const char* const binary_dir;        ///< the build tree
extern const char* const cohandle_exe;      ///< the built cohandle command
extern const char* const test_plugin_dir;   ///< the test fixture plugins (build tree's tests/plugins)
extern const char* const build_plugin_dir;  ///< the built stage plugins
}  // namespace cohandle::build_paths

// Short names the tests use; each is a const char*.
#define COHANDLE_SHARED_DATA_DIR (::cohandle::build_paths::shared_data_dir)
#define COHANDLE_SOURCE_DIR (::cohandle::build_paths::source_dir)
#define COHANDLE_BINARY_DIR (::cohandle::build_paths::binary_dir)
#define COHANDLE_EXE (::cohandle::build_paths::cohandle_exe)
#define COHANDLE_TEST_PLUGIN_DIR (::cohandle::build_paths::test_plugin_dir)
#define COHANDLE_BUILD_PLUGIN_DIR (::cohandle::build_paths::build_plugin_dir)

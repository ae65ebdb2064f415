cmake_minimum_required(VERSION 3.20)
project(cohandle VERSION 0.1.0 LANGUAGES CXX)

# Options default on only when cohandle is the top-level project.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(COHANDLE_TOP_LEVEL ON)
else()
  set(COHANDLE_TOP_LEVEL OFF)
endif()
option(COHANDLE_BUILD_TESTS "Build the GoogleTest suites" ${COHANDLE_TOP_LEVEL})
option(COHANDLE_BUILD_BENCHMARKS "Build the benchmarks in bench/" ${COHANDLE_TOP_LEVEL})
option(COHANDLE_BUILD_EXAMPLES "Build the examples" ${COHANDLE_TOP_LEVEL})
option(COHANDLE_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; scripts/fuzz)" OFF)
# cohandle run/sweep --mpi (docs/cluster.md): on when an MPI (Debian: libopenmpi-dev) is found.
find_package(MPI QUIET COMPONENTS CXX)
option(COHANDLE_WITH_MPI "Build cohandle run/sweep --mpi (needs MPI, e.g. libopenmpi-dev)" ${MPI_CXX_FOUND})
if(COHANDLE_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  find_program(COHANDLE_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)
# Build tree mirrors the install tree so the plugin search works the same in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(COHANDLE_PLUGIN_SUBDIR ${CMAKE_INSTALL_LIBDIR}/cohandle/plugins)
set(COHANDLE_BUILD_PLUGIN_DIR ${PROJECT_BINARY_DIR}/lib/cohandle/plugins)
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../..")
# Where the installed command looks for the installed plugins, relative to its own folder, so an
# installed tree finds its plugins wherever it is moved (docs/plugins.md, "Where the host looks").
file(RELATIVE_PATH COHANDLE_RELATIVE_PLUGIN_DIR /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${COHANDLE_PLUGIN_SUBDIR})

add_compile_options(-Wall -Wextra)

# A sanitizer build (scripts/test --sanitize): every target, plugins and tests included, is
# compiled and linked with these -fsanitize= checks, e.g. "address,undefined".
set(COHANDLE_SANITIZE "" CACHE STRING "Sanitizers to build with (-fsanitize= list, empty for none)")
if(COHANDLE_SANITIZE)
  add_compile_options(-fsanitize=${COHANDLE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${COHANDLE_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(CGAL REQUIRED)
find_package(Threads REQUIRED)
# SHA-256 for the stage cache's keys and payload checks (docs/cache.md).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# The interactive editor's HTTP server (cohandle serve, docs/editor.md): Debian's libcpp-httplib,
# a compiled library whose header must see the same CPPHTTPLIB_* options (pkg-config gives them).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

include(cmake/cohandle_plugin.cmake)
_cohandle_read_plugin_abi(${PROJECT_SOURCE_DIR}/framework/include/cohandle/version.h)

add_subdirectory(framework)
add_subdirectory(plugins)
add_subdirectory(web)

if(COHANDLE_BUILD_TESTS OR COHANDLE_BUILD_BENCHMARKS)
  include(cmake/cohandle_build_paths.cmake)
endif()
if(COHANDLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(COHANDLE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(COHANDLE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(COHANDLE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

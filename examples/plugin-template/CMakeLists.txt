# A cohandle stage plugin built outside the cohandle source tree: the kmeans clusterer.
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<cohandle install prefix>
#   cmake --build build && ctest --test-dir build
#   COHANDLE_PLUGIN_PATH=build/lib/cohandle/plugins cohandle plugins list
#   cmake --install build --prefix <cohandle install prefix>   # then cohandle finds it unaided
cmake_minimum_required(VERSION 3.20)
project(cohandle-kmeans VERSION 1.0.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# cohandle::core, cohandle::cohandle and cohandle_add_plugin(); any 0.x from 0.1 on.
find_package(cohandle 0.1 REQUIRED)

set(KMEANS_SOURCES src/kmeans.cpp src/kmeans_clusterer.cpp)

# libcohandle-kmeans.so in build/lib/cohandle/plugins, installed into the prefix's plugin folder;
# every build ends with `cohandle plugins check` on it.
cohandle_add_plugin(kmeans SOURCES src/plugin.cpp ${KMEANS_SOURCES})
target_compile_definitions(kmeans PRIVATE KMEANS_PLUGIN_VERSION="${PROJECT_VERSION}")
target_compile_options(kmeans PRIVATE -Wall -Wextra)

option(KMEANS_BUILD_TESTS "Build the plugin's tests" ON)
if(KMEANS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  # The algorithm and the stage are tested directly; the manifest through the built plugin.
  add_executable(kmeans_test test/kmeans_test.cpp test/manifest_test.cpp ${KMEANS_SOURCES})
  target_include_directories(kmeans_test PRIVATE src)
  target_link_libraries(kmeans_test PRIVATE cohandle::core GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS})
  # Only the manifest test needs the plugin's path; a define on one file keeps the others'
  # compiler cache entries independent of where the build is.
  set_source_files_properties(test/manifest_test.cpp PROPERTIES
    COMPILE_DEFINITIONS KMEANS_PLUGIN_FILE="$<TARGET_FILE:kmeans>")
  target_compile_options(kmeans_test PRIVATE -Wall -Wextra)
  add_dependencies(kmeans_test kmeans)
  include(GoogleTest)
  gtest_discover_tests(kmeans_test DISCOVERY_TIMEOUT 60)
  # The cohandle this plugin was built against accepts it (the same check the build runs).
  add_test(NAME kmeans.accepted_by_cohandle COMMAND cohandle::cohandle plugins check $<TARGET_FILE:kmeans>)
endif()

# libFuzzer targets (clang only): fuzz/<name>_fuzz for every parser of outside input. The whole
# build is instrumented with -fsanitize=fuzzer-no-link plus the sanitizers (scripts/fuzz sets the
# flags); these executables add the fuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "COHANDLE_BUILD_FUZZERS needs clang (libFuzzer): configure with CXX=clang++ (scripts/fuzz does)")
endif()
set(COHANDLE_FUZZ_TARGETS obj off ply stl gltf glb labels pipeline sweep model_json editor_api)
foreach(target ${COHANDLE_FUZZ_TARGETS})
  add_executable(${target}_fuzz fuzz_main.cpp)
  target_compile_definitions(${target}_fuzz PRIVATE COHANDLE_FUZZ_TARGET="${target}"
                             COHANDLE_FUZZ_PLUGIN_DIR="${COHANDLE_BUILD_PLUGIN_DIR}")
  target_link_libraries(${target}_fuzz PRIVATE cohandle::core)
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target}_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(${target}_fuzz cohandle_cli)
endforeach()

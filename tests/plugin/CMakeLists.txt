# Fixture plugins for test_plugin, one folder per case under tests/plugins/ so that a test can
# put exactly the cases it wants on a search path.
function(cohandle_add_test_plugin case)
  set(target cohandle_test_plugin_${case})
  add_library(${target} MODULE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/${case}.cpp)
  target_link_libraries(${target} PRIVATE cohandle::core)
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    OUTPUT_NAME ${case}
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/plugins/${case})
  add_dependencies(test_plugin ${target})
endfunction()

foreach(case good not_a_plugin abi_major abi_minor abi_older_minor abi_older_major missing_symbol crash hang register_throws bad_kind
             bad_schema shadow same_name wrong_kind exits large faulty)
  cohandle_add_test_plugin(${case})
endforeach()
# The shipped plugins are part of what the tests scan.
add_dependencies(test_plugin cohandle_plugin_given_labels)

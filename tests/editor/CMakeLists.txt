# The editor's C++ tests talk HTTP through cpp-httplib's client too.
target_link_libraries(test_editor PRIVATE PkgConfig::HTTPLIB)
if(COHANDLE_WEB_AVAILABLE)
  add_dependencies(test_editor cohandle_web)
  find_program(COHANDLE_CHROMIUM chromium)
  if(COHANDLE_CHROMIUM)
    # The page in headless Chromium against a real `cohandle serve` (docs/editor.md).
    add_test(NAME editor.browser
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:cohandle_cli> ${COHANDLE_NODE}
                     ${COHANDLE_NODE_MODULES} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser)
    set_tests_properties(editor.browser PROPERTIES LABELS editor RUN_SERIAL TRUE TIMEOUT 300)
  else()
    message(STATUS "chromium not found: the editor's browser test is not registered (apt-get install chromium)")
  endif()
endif()

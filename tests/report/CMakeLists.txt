# The C++ tests write reports through the command, which needs the bundle (built when CMake found
# node and npm); without it they skip and say why.
if(COHANDLE_WEB_AVAILABLE)
  target_compile_definitions(test_report PRIVATE COHANDLE_HAVE_REPORT_BUNDLE=1)
else()
  target_compile_definitions(test_report PRIVATE COHANDLE_HAVE_REPORT_BUNDLE=0)
endif()
# The browser test of the report: needs node (the bundle and playwright-core come from
# web/package-lock.json, installed by web/CMakeLists.txt) and Debian's Chromium.
if(COHANDLE_WEB_AVAILABLE)
  add_dependencies(test_report cohandle_web)
  # The page's mesh decoding, in node alone.
  add_test(NAME report.mesh_data COMMAND ${COHANDLE_NODE} --test ${PROJECT_SOURCE_DIR}/web/test/mesh_data_test.mjs)
  set_tests_properties(report.mesh_data PROPERTIES LABELS report)
  find_program(COHANDLE_CHROMIUM chromium)
  if(COHANDLE_CHROMIUM)
    add_test(NAME report.browser
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:cohandle_cli> ${COHANDLE_NODE}
                     ${COHANDLE_NODE_MODULES} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser)
    # Chromium and two cohandle processes: alone, so that they do not starve other tests.
    set_tests_properties(report.browser PROPERTIES LABELS report RUN_SERIAL TRUE TIMEOUT 300)
  else()
    message(STATUS "chromium not found: the report's browser test is not registered (apt-get install chromium)")
  endif()
endif()

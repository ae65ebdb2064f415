# The browser code (docs/report.md): `npm ci` into the build tree, then esbuild bundles
# src/report.js (with three.js and Chart.js) into share/cohandle/web/, where `cohandle report`
# finds it beside the command, in the build tree as in an installed tree.
# Needs node and npm (scripts/lib.sh installs them); without them the report cannot be built and
# `cohandle report` says so.
find_program(COHANDLE_NODE node)
find_program(COHANDLE_NPM npm)
set(COHANDLE_WEB_BUILD_DIR ${PROJECT_BINARY_DIR}/share/cohandle/web CACHE INTERNAL "")
set(COHANDLE_NODE_MODULES ${PROJECT_BINARY_DIR}/web/node_modules CACHE INTERNAL "")

if(NOT COHANDLE_NODE OR NOT COHANDLE_NPM)
  message(STATUS "node or npm not found: the report bundle (cohandle report) and its browser test are not built; "
                 "scripts/lib.sh installs nodejs")
  set(COHANDLE_WEB_AVAILABLE OFF CACHE INTERNAL "")
  return()
endif()
set(COHANDLE_WEB_AVAILABLE ON CACHE INTERNAL "")

set(web_work ${PROJECT_BINARY_DIR}/web)
# npm ci reads the lock file exactly; --prefer-offline uses the npm cache when it has the packages.
add_custom_command(
  OUTPUT ${web_work}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E make_directory ${web_work}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${web_work}
  COMMAND ${COHANDLE_NPM} ci --prefer-offline --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${web_work}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "npm ci (web/package-lock.json)"
  VERBATIM)

file(GLOB web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js ${CMAKE_CURRENT_SOURCE_DIR}/src/*.css)
add_custom_command(
  OUTPUT ${COHANDLE_WEB_BUILD_DIR}/cohandle-report.js ${COHANDLE_WEB_BUILD_DIR}/cohandle-report.css
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${web_work}/node_modules
          ${web_work}/node_modules/.bin/esbuild ${CMAKE_CURRENT_SOURCE_DIR}/src/report.js
          --bundle --minify --format=iife --target=es2020 --legal-comments=eof --log-level=warning
          --outfile=${COHANDLE_WEB_BUILD_DIR}/cohandle-report.js
  DEPENDS ${web_sources} ${web_work}/node_modules/.package-lock.json
  COMMENT "esbuild: the report bundle (share/cohandle/web)"
  VERBATIM)
# The editor page of cohandle serve (docs/editor.md): its bundle, its stylesheet and the page,
# which the server reads once when it starts.
add_custom_command(
  OUTPUT ${COHANDLE_WEB_BUILD_DIR}/cohandle-editor.js ${COHANDLE_WEB_BUILD_DIR}/cohandle-editor.css
         ${COHANDLE_WEB_BUILD_DIR}/editor.html
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${web_work}/node_modules
          ${web_work}/node_modules/.bin/esbuild ${CMAKE_CURRENT_SOURCE_DIR}/src/editor.js
          --bundle --minify --format=iife --target=es2020 --legal-comments=eof --log-level=warning
          --outfile=${COHANDLE_WEB_BUILD_DIR}/cohandle-editor.js
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/src/editor.html ${COHANDLE_WEB_BUILD_DIR}/editor.html
  DEPENDS ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/src/editor.html ${web_work}/node_modules/.package-lock.json
  COMMENT "esbuild: the editor bundle (share/cohandle/web)"
  VERBATIM)
add_custom_target(cohandle_web ALL DEPENDS ${COHANDLE_WEB_BUILD_DIR}/cohandle-report.js
                                           ${COHANDLE_WEB_BUILD_DIR}/cohandle-editor.js)

install(FILES ${COHANDLE_WEB_BUILD_DIR}/cohandle-report.js ${COHANDLE_WEB_BUILD_DIR}/cohandle-report.css
              ${COHANDLE_WEB_BUILD_DIR}/cohandle-editor.js ${COHANDLE_WEB_BUILD_DIR}/cohandle-editor.css
              ${COHANDLE_WEB_BUILD_DIR}/editor.html
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cohandle/web)

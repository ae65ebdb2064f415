# cohandle_add_plugin(): builds a cohandle stage plugin. One definition serves both the plugins
# shipped in this source tree and plugins built elsewhere against an installed cohandle
# (find_package(cohandle) includes this file); docs/plugins.md describes it.
#
#   cohandle_add_plugin(<name>
#                       [SOURCES] <source>...
#                       [LIBRARIES <target-or-library>...]   # linked privately
#                       [OUTPUT_NAME <file name part>]        # default <name>: libcohandle-<name>.so
#                       [OUTPUT_DIRECTORY <dir>]              # default: the build tree's plugin folder
#                       [INSTALL_DESTINATION <dir> | NO_INSTALL]
#                       [NO_CHECK])
#
# What it sets up:
# - a loadable module (CMake MODULE) linked to cohandle::core, compiled as C++17 with hidden
#   visibility (only the manifest function, which COHANDLE_PLUGIN marks, is exported), linked with
#   --no-undefined so a symbol the plugin lacks is a link error instead of a load failure;
# - the file name libcohandle-<OUTPUT_NAME>.so in OUTPUT_DIRECTORY, which defaults to
#   ${COHANDLE_BUILD_PLUGIN_DIR} (set by cohandle's own build) or else
#   ${CMAKE_BINARY_DIR}/lib/cohandle/plugins: the layout the cohandle command searches;
# - the plugin ABI: the library is compiled against the cohandle headers of cohandle::core, whose
#   version.h fixes the ABI version COHANDLE_PLUGIN writes into the manifest. The target property
#   COHANDLE_PLUGIN_ABI records it ("major.minor") for packaging scripts;
# - the manifest check: unless NO_CHECK is given, and when a cohandle command is known (the
#   imported cohandle::cohandle of an installed package, or cohandle_cli in cohandle's own build),
#   every build ends by running `cohandle plugins check` on the library, so a plugin whose stages
#   fail to register, whose schema is invalid or whose ABI the host refuses fails to build;
# - installation into INSTALL_DESTINATION, default ${COHANDLE_PLUGIN_SUBDIR} (the folder, relative
#   to the install prefix, where the installed cohandle command looks without any environment).
#
# The property COHANDLE_PLUGIN_TARGETS of the global scope lists every target made here.

# The plugin ABI this cohandle's headers define, read from version.h next to this file's package
# (or in the source tree) so that packages can name it without compiling anything.
function(_cohandle_read_plugin_abi version_header)
  file(STRINGS ${version_header} abi_lines REGEX "^#define COHANDLE_PLUGIN_ABI_(MAJOR|MINOR) [0-9]+")
  foreach(line ${abi_lines})
    if(line MATCHES "^#define COHANDLE_PLUGIN_ABI_(MAJOR|MINOR) ([0-9]+)")
      set(COHANDLE_PLUGIN_ABI_${CMAKE_MATCH_1} ${CMAKE_MATCH_2} PARENT_SCOPE)
    endif()
  endforeach()
endfunction()

function(cohandle_add_plugin name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_INSTALL;NO_CHECK"
                        "OUTPUT_NAME;OUTPUT_DIRECTORY;INSTALL_DESTINATION" "SOURCES;LIBRARIES")
  # Sources may also be given without the SOURCES keyword.
  set(sources ${arg_SOURCES} ${arg_UNPARSED_ARGUMENTS})
  if(NOT sources)
    message(FATAL_ERROR "cohandle_add_plugin(${name}): no SOURCES given")
  endif()
  if(arg_NO_INSTALL AND arg_INSTALL_DESTINATION)
    message(FATAL_ERROR "cohandle_add_plugin(${name}): NO_INSTALL and INSTALL_DESTINATION exclude each other")
  endif()
  if(NOT TARGET cohandle::core)
    message(FATAL_ERROR "cohandle_add_plugin(${name}): no target cohandle::core; call find_package(cohandle) first")
  endif()

  if(arg_OUTPUT_DIRECTORY)
    set(output_dir ${arg_OUTPUT_DIRECTORY})
  elseif(DEFINED COHANDLE_BUILD_PLUGIN_DIR)
    set(output_dir ${COHANDLE_BUILD_PLUGIN_DIR})
  else()
    set(output_dir ${CMAKE_BINARY_DIR}/lib/cohandle/plugins)
  endif()

  add_library(${name} MODULE ${sources})
  target_link_libraries(${name} PRIVATE cohandle::core ${arg_LIBRARIES})
  target_compile_features(${name} PRIVATE cxx_std_17)
  set_target_properties(${name} PROPERTIES
    PREFIX "libcohandle-"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    POSITION_INDEPENDENT_CODE ON
    LIBRARY_OUTPUT_DIRECTORY ${output_dir}
    COHANDLE_PLUGIN_ABI "${COHANDLE_PLUGIN_ABI_MAJOR}.${COHANDLE_PLUGIN_ABI_MINOR}")
  if(arg_OUTPUT_NAME)
    set_target_properties(${name} PROPERTIES OUTPUT_NAME ${arg_OUTPUT_NAME})
  endif()
  # Not with clang's sanitizers: their runtime is linked into the executable only, so a plugin
  # has undefined references to it by design.
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE
     AND NOT (CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND "${CMAKE_CXX_FLAGS} ${COHANDLE_SANITIZE}" MATCHES "sanitize|address|undefined"))
    target_link_options(${name} PRIVATE "LINKER:--no-undefined")
  endif()

  if(NOT arg_NO_CHECK)
    if(TARGET cohandle_cli)
      set(checker $<TARGET_FILE:cohandle_cli>)
      add_dependencies(${name} cohandle_cli)
    elseif(TARGET cohandle::cohandle)
      set(checker $<TARGET_FILE:cohandle::cohandle>)
    else()
      set(checker "")
    endif()
    if(checker)
      add_custom_command(TARGET ${name} POST_BUILD
        COMMAND ${checker} plugins check $<TARGET_FILE:${name}>
        COMMENT "Checking the manifest of plugin ${name}"
        VERBATIM)
    endif()
  endif()

  if(NOT arg_NO_INSTALL)
    if(arg_INSTALL_DESTINATION)
      set(destination ${arg_INSTALL_DESTINATION})
    elseif(DEFINED COHANDLE_PLUGIN_SUBDIR)
      set(destination ${COHANDLE_PLUGIN_SUBDIR})
    else()
      set(destination lib/cohandle/plugins)
    endif()
    install(TARGETS ${name} LIBRARY DESTINATION ${destination})
  endif()
  set_property(GLOBAL APPEND PROPERTY COHANDLE_PLUGIN_TARGETS ${name})
endfunction()

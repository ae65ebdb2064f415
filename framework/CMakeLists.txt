# libcohandle: one folder per concept under src/, headers under include/cohandle/.
file(GLOB_RECURSE COHANDLE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cohandle_core SHARED ${COHANDLE_CORE_SOURCES})
add_library(cohandle::core ALIAS cohandle_core)
set_target_properties(cohandle_core PROPERTIES
  OUTPUT_NAME cohandle
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})

include(GenerateExportHeader)
generate_export_header(cohandle_core
  BASE_NAME cohandle
  EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/cohandle/export.h)

target_include_directories(cohandle_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(cohandle_core PRIVATE
  COHANDLE_VERSION_STRING="${PROJECT_VERSION}"
  COHANDLE_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${COHANDLE_PLUGIN_SUBDIR}")
target_link_libraries(cohandle_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp Boost::filesystem ${CMAKE_DL_LIBS} Threads::Threads
          tinyobjloader::tinyobjloader_double TinyGLTF::TinyGLTF)

add_executable(cohandle_cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
file(GLOB COHANDLE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
target_sources(cohandle_cli PRIVATE ${COHANDLE_CLI_SOURCES})
set_target_properties(cohandle_cli PROPERTIES OUTPUT_NAME cohandle)
target_link_libraries(cohandle_cli PRIVATE cohandle::core CLI11::CLI11 yaml-cpp)

install(TARGETS cohandle_core cohandle_cli EXPORT cohandleTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/cohandle DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/cohandle/export.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cohandle)
set_target_properties(cohandle_core PROPERTIES EXPORT_NAME core)
set_target_properties(cohandle_cli PROPERTIES EXPORT_NAME cohandle)

# CMake package: find_package(cohandle) gives cohandle::core and cohandle_add_plugin().
include(CMakePackageConfigHelpers)
set(COHANDLE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cohandle)
install(EXPORT cohandleTargets NAMESPACE cohandle:: DESTINATION ${COHANDLE_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cohandleConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cohandleConfig.cmake INSTALL_DESTINATION ${COHANDLE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cohandleConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cohandleConfig.cmake ${PROJECT_BINARY_DIR}/cohandleConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/cohandle_plugin.cmake DESTINATION ${COHANDLE_CMAKE_DIR})

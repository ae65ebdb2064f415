# libcohandle: one folder per concept under src/, headers under include/cohandle/.
file(GLOB_RECURSE COHANDLE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cohandle_core SHARED ${COHANDLE_CORE_SOURCES})
add_library(cohandle::core ALIAS cohandle_core)
set_target_properties(cohandle_core PROPERTIES
  OUTPUT_NAME cohandle
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})

# A sanitizer build's library needs the sanitizer runtime in whatever links it, an installed
# tree's users (the SDK check's plugin template) included.
if(COHANDLE_SANITIZE)
  target_link_options(cohandle_core INTERFACE -fsanitize=${COHANDLE_SANITIZE})
endif()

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
  COHANDLE_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${COHANDLE_PLUGIN_SUBDIR}"
  COHANDLE_RELATIVE_PLUGIN_DIR="${COHANDLE_RELATIVE_PLUGIN_DIR}"
  COHANDLE_INSTALL_WEB_DIR="${CMAKE_INSTALL_FULL_DATADIR}/cohandle/web")
# Consumers of the installed package compile as C++17 too: the SDK headers need it.
target_compile_features(cohandle_core PUBLIC cxx_std_17)
target_link_libraries(cohandle_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp Boost::filesystem ${CMAKE_DL_LIBS} Threads::Threads OpenSSL::Crypto
          tinyobjloader::tinyobjloader_double TinyGLTF::TinyGLTF)

# cpp-httplib's options (CPPHTTPLIB_*_SUPPORT, from pkg-config) change its classes' layout, so
# the one file that includes it compiles with them; the rest of the library does not see them.
target_link_libraries(cohandle_core PRIVATE ${HTTPLIB_LINK_LIBRARIES})
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/editor/editor_server.cpp PROPERTIES
  COMPILE_OPTIONS "${HTTPLIB_CFLAGS_OTHER}" INCLUDE_DIRECTORIES "${HTTPLIB_INCLUDE_DIRS}")

add_executable(cohandle_cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
file(GLOB COHANDLE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
target_sources(cohandle_cli PRIVATE ${COHANDLE_CLI_SOURCES})
set_target_properties(cohandle_cli PROPERTIES OUTPUT_NAME cohandle)
target_link_libraries(cohandle_cli PRIVATE cohandle::core CLI11::CLI11 yaml-cpp)
# Only the command links MPI: the library and the plugins stay free of it (docs/cluster.md).
if(COHANDLE_WITH_MPI)
  target_link_libraries(cohandle_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(cohandle_cli PRIVATE COHANDLE_HAVE_MPI=1)
endif()

# The SDK: the headers a stage plugin is written against, and the only ones installed. The rest
# of include/cohandle (the pipeline, the plugin host, the learning code, the algorithm cores the
# shipped plugins use) stays private to this tree; docs/plugins.md ("The SDK") explains the split.
# An SDK header may include only SDK headers (tests/sdk checks it, in the sources and in an
# installed tree).
set(COHANDLE_SDK_HEADERS
  error.h
  version.h
  core/fnv1a.h
  core/format_number.h
  core/parallel.h
  core/progress.h
  model/abstraction.h
  model/clustering.h
  model/collection.h
  model/deform_result.h
  model/edit.h
  model/ground_truth.h
  model/handle_model.h
  model/mesh.h
  model/segmentation.h
  model/shape.h
  model/surface.h
  params/param_schema.h
  params/resolve_params.h
  stages/stage.h
  stages/segmenter.h
  stages/abstractor.h
  stages/clusterer.h
  stages/propagator.h
  stages/deformer.h
  plugin/manifest.h
  io/mesh_io.h
  # Helpers for implementing the stage contracts.
  segment/faces_by_segment.h
  cluster/check_clustering_input.h
  cluster/clustering_from_labels.h
  geometry/check_closed_volume.h
  geometry/dominant_axis_tags.h
  geometry/fit_primitives.h
  geometry/face_set_moments.h
  geometry/pca.h
  geometry/primitive_mesh.h
  geometry/sample_surface.h
  geometry/arap.h
  geometry/triangle_distance.h
  geometry/segment_pieces.h)
set(COHANDLE_SDK_HEADERS ${COHANDLE_SDK_HEADERS} PARENT_SCOPE)
foreach(header ${COHANDLE_SDK_HEADERS})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include/cohandle/${header})
    message(FATAL_ERROR "SDK header cohandle/${header} is listed in framework/CMakeLists.txt but does not exist")
  endif()
  get_filename_component(folder ${header} DIRECTORY)
  install(FILES include/cohandle/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cohandle/${folder})
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/include/cohandle/export.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cohandle)
# The list, for the tests in tests/sdk.
string(REPLACE ";" "\n" sdk_header_lines "${COHANDLE_SDK_HEADERS};export.h")
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/sdk_headers.txt CONTENT "${sdk_header_lines}\n")

install(TARGETS cohandle_core cohandle_cli EXPORT cohandleTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set_target_properties(cohandle_core PROPERTIES EXPORT_NAME core)
set_target_properties(cohandle_cli PROPERTIES EXPORT_NAME cohandle)

# CMake package: find_package(cohandle) gives cohandle::core, cohandle::cohandle (the command)
# and cohandle_add_plugin().
include(CMakePackageConfigHelpers)
set(COHANDLE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cohandle)
install(EXPORT cohandleTargets NAMESPACE cohandle:: DESTINATION ${COHANDLE_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cohandleConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cohandleConfig.cmake INSTALL_DESTINATION ${COHANDLE_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR COHANDLE_PLUGIN_SUBDIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cohandleConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cohandleConfig.cmake ${PROJECT_BINARY_DIR}/cohandleConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/cohandle_plugin.cmake DESTINATION ${COHANDLE_CMAKE_DIR})

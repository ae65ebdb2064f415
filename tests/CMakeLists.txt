# One GoogleTest executable per concept folder: tests/<concept>/*_test.cpp -> test_<concept>.
include(GoogleTest)
# The build's paths (COHANDLE_SOURCE_DIR, COHANDLE_EXE, ...) come from support/build_paths.h,
# which test_support.h includes (cmake/cohandle_build_paths.cmake).
add_library(cohandle_test_support INTERFACE)
target_include_directories(cohandle_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cohandle_test_support INTERFACE cohandle_build_paths cohandle::core GTest::gtest GTest::gtest_main)

# Concepts whose tests must not run alongside each other: sdk installs the build tree, and
# every installation rewrites the one install_manifest.txt of the build tree.
set(COHANDLE_SERIAL_TEST_CONCEPTS sdk)

file(GLOB COHANDLE_TEST_CONCEPTS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(concept ${COHANDLE_TEST_CONCEPTS})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${concept})
    file(GLOB concept_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${concept}/*_test.cpp)
    if(concept_sources)
      add_executable(test_${concept} ${concept_sources})
      target_link_libraries(test_${concept} PRIVATE cohandle_test_support)
      # End-to-end tests run the command and the plugins, so build them first.
      add_dependencies(test_${concept} cohandle_cli)
      set(concept_properties LABELS ${concept})
      if(concept IN_LIST COHANDLE_SERIAL_TEST_CONCEPTS)
        list(APPEND concept_properties RUN_SERIAL TRUE)
      endif()
      gtest_discover_tests(test_${concept} DISCOVERY_TIMEOUT 60 PROPERTIES ${concept_properties})
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concept}/CMakeLists.txt)
      add_subdirectory(${concept})
    endif()
  endif()
endforeach()

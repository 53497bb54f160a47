# One GoogleTest executable per folder of tests/ (tests/<module>/*.cpp -> test_<module>).
# Test data lives beside the tests; TWOPASS_SOURCE_DIR lets tests find it and scenes/.
function(twopass_test_suite module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${module} PRIVATE
    TWOPASS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TWOPASS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

twopass_test_suite(core twopass_core)
twopass_test_suite(materials twopass_materials)
twopass_test_suite(scene twopass_scene)
twopass_test_suite(gltf twopass_gltf)
twopass_test_suite(image twopass_image)
twopass_test_suite(path_tracer twopass_path_tracer twopass_gltf)
twopass_test_suite(pass1 twopass_pass1 twopass_gltf)
# Command-line tests run build/twopass as a user would (exit codes, messages, outputs).
twopass_test_suite(cli twopass_core)
if(TARGET test_cli)
  add_dependencies(test_cli twopass)
endif()

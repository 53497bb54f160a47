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
twopass_test_suite(media twopass_media)
twopass_test_suite(scene twopass_scene)
twopass_test_suite(gltf twopass_gltf)
twopass_test_suite(image twopass_image)
twopass_test_suite(path_tracer twopass_path_tracer twopass_gltf)
twopass_test_suite(pass1 twopass_pass1 twopass_firstpass twopass_gltf twopass_path_tracer)
# The solution pass 2 reads (made by the solver for the tests).
twopass_test_suite(pass1_solution twopass_pass1 twopass_gltf)
# The first-pass image (pass 1 seen from a camera).
twopass_test_suite(firstpass twopass_firstpass twopass_pass1 twopass_gltf)
twopass_test_suite(pass2 twopass_pass2 twopass_pass1 twopass_firstpass twopass_path_tracer twopass_gltf)
# Classic progressive-refinement radiosity, the lecture's baseline.
twopass_test_suite(radiosity twopass_radiosity twopass_gltf)
# Jensen's photon mapping, the other baseline (its caustic reference: the path tracer's).
twopass_test_suite(photonmap twopass_photonmap twopass_path_tracer twopass_gltf)
# The scene library: every file of scenes/ loads, is lit and renders (scenes/manifest.json).
twopass_test_suite(scenes twopass_path_tracer twopass_pass1 twopass_firstpass twopass_pass2 twopass_gltf)
# The comparison page's pieces (LUT, half floats, gzip, base64) and its assembly.
twopass_test_suite(report twopass_report)
# The page of `twopass report` in headless Chromium over WebDriver; skipped (exit 77, with the
# reason) where chromium or chromedriver is missing. Not in the sanitizer build: the page and
# the browser are the same there, and the CLI tests run `twopass report` itself under both.
if(NOT TWOPASS_SANITIZE)
  add_test(NAME report.browser
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/check_page.py --twopass $<TARGET_FILE:twopass>
                   --out ${PROJECT_BINARY_DIR}/test-output/report/browser)
  set_tests_properties(report.browser PROPERTIES LABELS "report;browser" SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
# Command-line tests run build/twopass as a user would (exit codes, messages, outputs).
twopass_test_suite(cli twopass_cli)
if(TARGET test_cli)
  add_dependencies(test_cli twopass)
endif()

# Every glTF file of scenes/ passes the Khronos validator with zero errors.
add_test(NAME scenes.khronos_validator COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/validate-scenes.sh)
set_tests_properties(scenes.khronos_validator PROPERTIES LABELS scenes)

# The one-way flow of the architecture: each folder includes only the folders below it.
add_test(NAME architecture.include_direction COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture.include_direction PROPERTIES LABELS architecture)

# `twopass farm slurm` against a real one-node Slurm cluster the test starts and stops itself
# (tests/farm/); exit 77 = skipped, with the reason printed, where its daemons cannot start.
# It runs in the sanitizer suite too: there it checks the instrumented twopass under Slurm (a
# finding fails a job, which the test sees in scontrol's exit codes).
add_test(NAME farm.slurm_cluster
         COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/farm/slurm_farm_test.py $<TARGET_FILE:twopass>
                 ${PROJECT_SOURCE_DIR}/scenes/cornell-box/cornell-box.gltf)
set_tests_properties(farm.slurm_cluster PROPERTIES LABELS farm SKIP_RETURN_CODE 77 TIMEOUT 300)

# libFuzzer harnesses (TWOPASS_FUZZ=ON, clang only; scripts/fuzz.sh builds them in
# build-fuzz/ and runs them). The whole project is compiled with coverage for the fuzzer and
# AddressSanitizer + UndefinedBehaviorSanitizer (CMakeLists.txt); only the harnesses link
# libFuzzer's main.
function(twopass_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE TWOPASS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

twopass_fuzzer(fuzz_gltf twopass_gltf)
twopass_fuzzer(fuzz_solution twopass_pass1_solution twopass_gltf)
twopass_fuzzer(fuzz_options twopass_cli)
twopass_fuzzer(fuzz_image twopass_image)

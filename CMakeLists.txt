cmake_minimum_required(VERSION 3.25)
project(twopass LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The executable lands at build/twopass, as the README promises.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(TWOPASS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TWOPASS_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The second suite of `scripts/test.sh --sanitize`, in build-sanitize/.
option(TWOPASS_SANITIZE "Build with AddressSanitizer (leaks included) and UndefinedBehaviorSanitizer" OFF)
# The libFuzzer harnesses of tests/fuzz/ (clang only), in build-fuzz/ by scripts/fuzz.sh.
option(TWOPASS_FUZZ "Build the libFuzzer harnesses (clang), everything with ASan + UBSan" OFF)

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(TinyGLTF REQUIRED)
# Debian 12's OpenImageIO exports /usr/include/opencv4 as an include directory although
# OIIO's headers never need it; without libopencv-dev installed CMake refuses to generate.
# Drop include directories that do not exist.
foreach(property INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(directories OpenImageIO::OpenImageIO ${property})
  if(directories)
    set(existing)
    foreach(directory IN LISTS directories)
      if(EXISTS ${directory})
        list(APPEND existing ${directory})
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${property} "${existing}")
  endif()
endforeach()
find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
find_package(Threads REQUIRED)

add_library(twopass_warnings INTERFACE)
target_compile_options(twopass_warnings INTERFACE -Wall -Wextra)
# Every project target links twopass_warnings (through twopass_core), so the sanitizers reach
# all of them. A finding ends the process: -fno-sanitize-recover makes UBSan fatal, and
# core/sanitizer_options.cpp, compiled into every executable, sets the runtime options
# (halt on error, leaks, stack traces, a distinct exit code) for ctest, for the `twopass`
# the CLI tests spawn and for a run by hand alike.
if(TWOPASS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TWOPASS_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for the fuzzer in every project library; the harnesses add libFuzzer's main.
  set(sanitize_flags -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                     -fno-sanitize-recover=undefined,float-cast-overflow)
  target_compile_options(twopass_warnings INTERFACE -fsanitize=fuzzer-no-link ${sanitize_flags})
  target_link_options(twopass_warnings INTERFACE ${sanitize_flags})
  target_sources(twopass_warnings INTERFACE
    $<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:${PROJECT_SOURCE_DIR}/core/sanitizer_options.cpp>)
elseif(TWOPASS_SANITIZE)
  # GCC's "undefined" leaves out float-cast-overflow: a NaN or huge float made an integer (a
  # pixel, a bin, an index) is undefined behaviour too.
  set(sanitize_flags -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                     -fno-sanitize-recover=undefined,float-cast-overflow)
  # GCC warns more falsely under the sanitizers (its manual says so): in std::regex here.
  target_compile_options(twopass_warnings INTERFACE ${sanitize_flags} -Wno-maybe-uninitialized)
  target_link_options(twopass_warnings INTERFACE ${sanitize_flags})
  target_sources(twopass_warnings INTERFACE
    $<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:${PROJECT_SOURCE_DIR}/core/sanitizer_options.cpp>)
endif()

# twopass_module(NAME DIR DEPS...): a library from the .cpp files of one folder (header-only
# while the folder has none), so each folder owns its sources without editing this file.
function(twopass_module name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_link_libraries(${name} PUBLIC twopass_core ${ARGN})
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE twopass_core ${ARGN})
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(materials)
add_subdirectory(media)
add_subdirectory(scene)
add_subdirectory(image)
add_subdirectory(path_tracer)
add_subdirectory(pass1_solution)
add_subdirectory(pass1_hmcr)
add_subdirectory(firstpass_image)
add_subdirectory(pass2_gather)
add_subdirectory(radiosity)
add_subdirectory(photonmap)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(cli)

if(TWOPASS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(TWOPASS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(TWOPASS_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# The subcommands live in a library so tests can link them; the executable is main.cpp.
file(GLOB cli_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM cli_sources ${PROJECT_SOURCE_DIR}/cli/main.cpp)
add_library(twopass_cli STATIC ${cli_sources})
target_link_libraries(twopass_cli PUBLIC twopass_gltf twopass_render twopass_report twopass_image TBB::tbb Threads::Threads)
target_compile_definitions(twopass_cli PRIVATE TWOPASS_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
# The executable's own allocation functions (core/huge_page_new.cpp: large blocks on huge pages),
# except under the sanitizers: AddressSanitizer's own find new[] freed by delete and the like,
# which these (malloc and free underneath) would hide.
if(TWOPASS_SANITIZE)
  add_executable(twopass main.cpp)
else()
  add_executable(twopass main.cpp ${PROJECT_SOURCE_DIR}/core/huge_page_new.cpp)
endif()
target_link_libraries(twopass PRIVATE twopass_cli)

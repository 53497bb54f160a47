find_package(nlohmann_json 3 REQUIRED)

twopass_module(twopass_image image OpenImageIO::OpenImageIO PkgConfig::OCIO nlohmann_json::nlohmann_json TBB::tbb)

# The shipped OCIO config travels with the build: copied next to the executables
# (build/share/twopass/ocio/config.ocio), found at run time relative to /proc/self/exe, with
# the source tree's copy as the compile-time fallback.
set(twopass_ocio_source ${PROJECT_SOURCE_DIR}/config/ocio/config.ocio)
set(twopass_ocio_copy ${CMAKE_BINARY_DIR}/share/twopass/ocio/config.ocio)
add_custom_command(
  OUTPUT ${twopass_ocio_copy}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${twopass_ocio_source} ${twopass_ocio_copy}
  DEPENDS ${twopass_ocio_source}
  COMMENT "Copying the shipped OCIO config")
add_custom_target(twopass_ocio_config DEPENDS ${twopass_ocio_copy})
add_dependencies(twopass_image twopass_ocio_config)
target_compile_definitions(twopass_image PRIVATE TWOPASS_SHIPPED_OCIO_CONFIG="${twopass_ocio_source}")

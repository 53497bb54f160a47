file(GLOB bench_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} ${PROJECT_SOURCE_DIR}/core/huge_page_new.cpp)
  target_link_libraries(${name} PRIVATE twopass_gltf twopass_path_tracer twopass_pass1 benchmark::benchmark TBB::tbb)
  target_compile_definitions(${name} PRIVATE TWOPASS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The speed-against-accuracy chart renders with every method (pass 2 too) and draws with
# OpenImageIO; it has its own plain main() (benchmark::benchmark brings no main of its own).
if(TARGET speed_accuracy)
  target_link_libraries(speed_accuracy PRIVATE twopass_render twopass_image OpenImageIO::OpenImageIO)
endif()
# The temporal-stability bench renders through the method layer too (bench/TEMPORAL.md).
if(TARGET temporal_stability)
  target_link_libraries(temporal_stability PRIVATE twopass_render twopass_image OpenImageIO::OpenImageIO)
endif()
# The gather mixture at points in media (bench/MEDIA.md) reads pass 2's tables.
if(TARGET bench_volume_mixture)
  target_link_libraries(bench_volume_mixture PRIVATE twopass_pass2)
endif()

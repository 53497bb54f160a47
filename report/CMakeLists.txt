# zlib: the page's images are gzip-compressed (the browser's DecompressionStream inflates them).
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
twopass_module(twopass_report report twopass_image ZLIB::ZLIB nlohmann_json::nlohmann_json)

set(report_assets ${CMAKE_CURRENT_SOURCE_DIR}/page.html ${CMAKE_CURRENT_SOURCE_DIR}/page.css
                  ${CMAKE_CURRENT_SOURCE_DIR}/page.js)
set(report_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/page_assets.cpp)
add_custom_command(
  OUTPUT ${report_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUTPUT=${report_assets_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${report_assets} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the report page's template, style and script")
target_sources(twopass_report PRIVATE ${report_assets_cpp})

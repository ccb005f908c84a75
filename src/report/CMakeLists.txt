# `pdwcam report`: the self-contained HTML report (data as JSON, scripts embedded).
# three.js comes from Debian's libjs-three (scripts/install-deps.sh installs it); the build
# embeds the copy it finds, so the report needs no network and no file beside it.
find_file(PDWCAM_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
find_file(PDWCAM_ORBIT_CONTROLS_JS OrbitControls.js
          PATHS /usr/share/javascript/three/examples/js/controls NO_DEFAULT_PATH)
if(NOT PDWCAM_THREE_JS OR NOT PDWCAM_ORBIT_CONTROLS_JS)
  message(FATAL_ERROR "three.js not found: install Debian's libjs-three (scripts/install-deps.sh)")
endif()
set(PDWCAM_REPORT_ASSETS ${PDWCAM_THREE_JS} ${PDWCAM_ORBIT_CONTROLS_JS}
    ${PROJECT_SOURCE_DIR}/share/report/report-app.js ${PROJECT_SOURCE_DIR}/share/report/report-style.css)
string(REPLACE ";" "|" PDWCAM_REPORT_ASSET_LIST "${PDWCAM_REPORT_ASSETS}")
set(PDWCAM_EMBEDDED_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp)
add_custom_command(
  OUTPUT ${PDWCAM_EMBEDDED_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${PDWCAM_EMBEDDED_ASSETS} -DNAMESPACE=pdw::report
          -DHEADER=report/assets.hpp -DFUNCTION=embedded_report_assets
          "-DFILES=${PDWCAM_REPORT_ASSET_LIST}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${PDWCAM_REPORT_ASSETS} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the report's scripts (three.js r111, OrbitControls, report-app.js)"
  VERBATIM)
add_library(pdw_report STATIC report.cpp ${PDWCAM_EMBEDDED_ASSETS})
target_link_libraries(pdw_report PUBLIC pdw_gcode pdw_sim pdw_design pdw_presets pdw_core)
target_include_directories(pdw_report PUBLIC ${PROJECT_SOURCE_DIR}/src)
pdwcam_target_warnings(pdw_report)

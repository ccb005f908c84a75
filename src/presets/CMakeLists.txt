# Printer, material and process presets: the structs, their JSON (embedded or user files),
# inheritance, the limits they must respect. Used by design (typed references), gcode, sim
# (through the job layer) and batch alike.
file(GLOB PDWCAM_PRESET_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/presets/*.json)
string(REPLACE ";" "|" PDWCAM_PRESET_LIST "${PDWCAM_PRESET_FILES}")
set(PDWCAM_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_presets.cpp)
add_custom_command(
  OUTPUT ${PDWCAM_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${PDWCAM_EMBEDDED_CPP} -DNAMESPACE=pdw::presets
          "-DFILES=${PDWCAM_PRESET_LIST}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${PDWCAM_PRESET_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding presets/*.json"
  VERBATIM)

add_library(pdw_presets STATIC presets.cpp prusa_ini.cpp ${PDWCAM_EMBEDDED_CPP})
target_link_libraries(pdw_presets PUBLIC pdw_core)
target_include_directories(pdw_presets PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
pdwcam_target_warnings(pdw_presets)

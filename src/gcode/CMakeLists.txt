add_library(pdw_gcode STATIC toolpath.cpp estimate.cpp writer.cpp compile.cpp
                             toolpath_svg.cpp reader.cpp lint.cpp lint_rules.cpp lint_format.cpp)
target_link_libraries(pdw_gcode PUBLIC pdw_design pdw_presets pdw_core)
target_include_directories(pdw_gcode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
pdwcam_target_warnings(pdw_gcode)

# The job layer: a design and its presets loaded once, and everything the modules derive from
# the process values (rod section, sliding gap, fillet, graph options) in one place. The front
# ends (app, batch) call it instead of gluing the modules themselves.
add_library(pdw_job STATIC job.cpp)
target_link_libraries(pdw_job PUBLIC pdw_sim pdw_gcode pdw_design pdw_presets pdw_core)
target_include_directories(pdw_job PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
pdwcam_target_warnings(pdw_job)

add_library(pdw_batch STATIC sweep.cpp plate.cpp batch.cpp manifest.cpp)
target_link_libraries(pdw_batch PUBLIC pdw_job pdw_gcode pdw_design pdw_core PRIVATE Threads::Threads)
pdwcam_target_warnings(pdw_batch)

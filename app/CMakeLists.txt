add_executable(pdwcam main.cpp)
target_link_libraries(pdwcam PRIVATE pdw_batch pdw_sim pdw_gcode pdw_design pdw_core CLI11::CLI11)
pdwcam_target_warnings(pdwcam)
set_target_properties(pdwcam PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

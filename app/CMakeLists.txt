# The command line: one file per subcommand (cmd_*.cpp), shared helpers in common.cpp.
add_executable(pdwcam main.cpp common.cpp cmd_compile.cpp cmd_show.cpp cmd_simulate.cpp
                      cmd_preview.cpp cmd_presets.cpp cmd_lint.cpp cmd_batch.cpp help.cpp)
target_link_libraries(pdwcam PRIVATE pdw_job pdw_batch pdw_sim pdw_gcode pdw_design pdw_presets
                                     pdw_core CLI11::CLI11)
pdwcam_target_warnings(pdwcam)
set_target_properties(pdwcam PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

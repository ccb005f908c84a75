add_executable(fuzz_lint fuzz_lint.cpp)
target_link_libraries(fuzz_lint PRIVATE pdw_gcode)
target_link_options(fuzz_lint PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_design fuzz_design.cpp)
target_link_libraries(fuzz_design PRIVATE pdw_job pdw_gcode pdw_design pdw_core)
target_compile_definitions(fuzz_design PRIVATE PDWCAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_options(fuzz_design PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_ini fuzz_ini.cpp)
target_link_libraries(fuzz_ini PRIVATE pdw_job pdw_gcode pdw_design pdw_presets pdw_core)
target_compile_definitions(fuzz_ini PRIVATE PDWCAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_options(fuzz_ini PRIVATE -fsanitize=fuzzer)

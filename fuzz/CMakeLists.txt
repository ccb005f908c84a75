add_executable(fuzz_lint fuzz_lint.cpp)
target_link_libraries(fuzz_lint PRIVATE pdw_gcode)
target_link_options(fuzz_lint PRIVATE -fsanitize=fuzzer)

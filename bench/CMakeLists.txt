# Benchmarks (outside ctest): build with the release preset, run bench/run.sh.
add_executable(bench_compile bench_compile.cpp)
target_link_libraries(bench_compile PRIVATE pdw_job pdw_gcode pdw_design pdw_core benchmark::benchmark)
target_compile_definitions(bench_compile PRIVATE PDWCAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pdwcam_target_warnings(bench_compile)

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE pdw_job pdw_sim pdw_design pdw_core)
target_include_directories(bench_sim PRIVATE ${PROJECT_SOURCE_DIR}/tests) # support/pull_design.hpp
target_compile_definitions(bench_sim PRIVATE PDWCAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pdwcam_target_warnings(bench_sim)

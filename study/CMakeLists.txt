# The speed-accuracy study (docs/speed-accuracy.md): a library the tests exercise at a tiny size
# and the pdwcam-study tool that regenerates the docs (bench/speed_accuracy.sh). Not installed.
add_library(pdw_study STATIC speed_accuracy.cpp failure_map.cpp runs.cpp report.cpp)
target_link_libraries(pdw_study PUBLIC pdw_job pdw_sim pdw_design pdw_core)
target_include_directories(pdw_study PUBLIC ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
pdwcam_target_warnings(pdw_study)

add_executable(pdwcam-study main.cpp)
target_link_libraries(pdwcam-study PRIVATE pdw_study CLI11::CLI11)
target_compile_definitions(pdwcam-study PRIVATE PDWCAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pdwcam_target_warnings(pdwcam-study)

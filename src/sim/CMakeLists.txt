# The simulator: rod energies, the rod-network model, CHOLMOD, Newton, load cases and
# homogenisation. Knows the strand graph, never G-code.
add_library(pdw_sim STATIC rest_curve.cpp network.cpp network_energy.cpp network_layout.cpp build.cpp linear_solver.cpp supernodal.cpp newton.cpp
                            continuation.cpp bloch.cpp symmetry.cpp
                            simulate.cpp report.cpp homogenize.cpp homogenize_detail.cpp
                            finite_strain.cpp supercell.cpp validate.cpp)
target_link_libraries(pdw_sim PUBLIC pdw_design pdw_core PRIVATE CHOLMOD::CHOLMOD Eigen3::Eigen Threads::Threads)
target_include_directories(pdw_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
pdwcam_target_warnings(pdw_sim)

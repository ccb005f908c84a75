# The simulator (issue #4) builds on the strand graph; the module starts empty.
add_library(pdw_sim INTERFACE)
target_link_libraries(pdw_sim INTERFACE pdw_design)

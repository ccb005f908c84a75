# `pdwcam inverse`: target files, the search space and its symmetries, the search, outputs.
# On the job layer (preview, compile) and the sweep's parameters; no CGAL or Eigen of its own.
add_library(pdw_inverse STATIC target.cpp space.cpp search.cpp output.cpp)
target_link_libraries(pdw_inverse PUBLIC pdw_batch pdw_job pdw_sim pdw_design pdw_core
                      PRIVATE Threads::Threads)
target_include_directories(pdw_inverse PUBLIC ${PROJECT_SOURCE_DIR}/src)
pdwcam_target_warnings(pdw_inverse)
# GCC 12 misreads the bound of the memcmp behind std::vector<std::uint8_t>'s operator< at -O3
# (a known false positive of -Wstringop-overread); assignments are compared and kept in sets
# that way, here and by the code that uses them (PUBLIC).
target_compile_options(pdw_inverse PUBLIC $<$<CXX_COMPILER_ID:GNU>:-Wno-stringop-overread>)

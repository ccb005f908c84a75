add_library(pdw_design STATIC design_json.cpp strand.cpp spline.cpp connections.cpp pattern_common.cpp
                              pattern_grid.cpp pattern_squares.cpp pattern_circles.cpp
                              pattern_curve.cpp
                              graph_svg.cpp)
target_link_libraries(pdw_design PUBLIC pdw_presets pdw_core)
pdwcam_target_warnings(pdw_design)

# CGAL stays in one translation unit of its own library (slow to compile; ccache-friendly).
add_library(pdw_design_cgal OBJECT crossings.cpp)
target_link_libraries(pdw_design_cgal PRIVATE pdw_core CGAL::CGAL)
target_sources(pdw_design PRIVATE $<TARGET_OBJECTS:pdw_design_cgal>)
target_link_libraries(pdw_design PRIVATE CGAL::CGAL)

#pragma once
// Small designs and models for the simulator tests.

#include "design/design.hpp"
#include "design/strand_graph.hpp"
#include "sim/build.hpp"

#include <memory>
#include <string>

namespace pdw::sim::test {

inline design::StrandGraph graph_of(const std::string& json) {
    return design::build_strand_graph(design::parse_design(json, "test.json"));
}

/// A 2 x 2 grid cell assignment: fused, sliding (both sliders) and fused again.
inline std::string mixed_grid_json(int n = 3, double pitch = 4) {
    return R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": )" +
           std::to_string(n) + R"(, "columns": )" + std::to_string(n) + R"(, "pitch_mm": )" +
           std::to_string(pitch) +
           R"(, "overhang_mm": 2, "connections": {"cell": {"types": [["F", "H"], ["V", "F"]]}}}]})";
}

} // namespace pdw::sim::test

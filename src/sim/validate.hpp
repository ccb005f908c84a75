#pragma once
// The main job's check before compiling: the cheapest model that answers "will this weave
// behave as drawn?" - strands that nothing holds, sliding crossings that cannot slide, and the
// small-strain stiffness of the periodic cell with any zero-stiffness mechanism.

#include "design/design.hpp"
#include "design/strand_graph.hpp"
#include "sim/model.hpp"

#include <string>
#include <vector>

namespace pdw::sim {

struct ValidationReport {
    std::string stiffness; ///< one line, or why there is none (not periodic)
    std::vector<std::string> warnings;
    double seconds = 0;
};

/// `sliding_gap_mm`: closest a channel comes to a fixed feature (the strand width).
ValidationReport validate_design(const design::Design& design, const design::StrandGraph& graph,
                                 const Section& section, double sliding_gap_mm);

} // namespace pdw::sim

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

/// `model`: the process-derived model options (sliding gap, fillet, graph options; see
/// job::model_options); the check chooses its own discretisation.
ValidationReport validate_design(const design::Design& design, const design::StrandGraph& graph,
                                 const Section& section, const ModelOptions& model);

} // namespace pdw::sim

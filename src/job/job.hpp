#pragma once
// The job layer: between the modules (design, presets, sim, gcode) and the front ends (app,
// batch). A design is read once with its presets resolved (design::load_design); everything the
// modules need from the process values is derived here and nowhere else:
//   - the rod section (material modulus and Poisson ratio, printed strand width x height),
//   - the model options: sliding gap, rest-shape fillet and crossing merge distance, all the
//     strand width,
//   - the strand graph's options (merge distance = strand width) for G-code and mechanics alike.

#include "design/design.hpp"
#include "design/strand_graph.hpp"
#include "gcode/compile.hpp"
#include "sim/homogenize.hpp"
#include "sim/model.hpp"
#include "sim/simulate.hpp"
#include "sim/validate.hpp"

namespace pdw::job {

/// The strand graph's options for this process: crossings nearer than the strand width merge.
design::GraphOptions graph_options(const presets::PresetSet& presets);

/// The printed strand as the simulator's rod cross-section (an ellipse, width x height).
sim::Section section(const presets::PresetSet& presets);

/// Model options derived from the design's process and patterns: the sliding limits where the
/// printed channels meet what is fixed on their sliders (the toolpath's channel shapes and long
/// sides; `sliding_gap_mm` > 0: one uniform gap instead), the channels' stiffness bias, the
/// rest-shape fillet of polyline corners (the strand width, as printed) and the graph options
/// of generated patches.
sim::ModelOptions model_options(const design::Design& design, double sliding_gap_mm = 0);

/// The design's strand graph, with the process's options.
design::StrandGraph strand_graph(const design::Design& design);

/// The main job's fabrication half: strand graph, toolpath, G-code, self-lint.
gcode::CompileResult compile(const design::Design& design, bool self_lint = true);

/// The main job's check by simulation, on the graph `compile` built.
sim::ValidationReport validate(const design::Design& design, const design::StrandGraph& graph);

/// `preview`: homogenisation with the process-derived section and model options (sliding gap,
/// fillet, graph options replace the caller's; its discretisation, strain, directions, model
/// kind and budgets stay). `sliding_gap_mm` > 0 overrides the strand width as the gap.
sim::HomogenizationResult preview(const design::Design& design, sim::HomogenizationOptions options,
                                  double sliding_gap_mm = 0);

/// `simulate`: `spec` (the design's simulation block, possibly changed by the caller) on
/// `graph` (from strand_graph(design); the result's network refers to it, so it must outlive
/// the result), with the process-derived section and model options as for preview.
sim::SimulationResult simulate(const design::Design& design, const design::StrandGraph& graph,
                               const design::SimulationSpec& spec, sim::SimulationOptions options,
                               double sliding_gap_mm = 0);

} // namespace pdw::job

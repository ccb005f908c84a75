#include "job/job.hpp"

namespace pdw::job {

design::GraphOptions graph_options(const presets::PresetSet& ps) {
    design::GraphOptions o;
    o.merge_distance_mm = ps.process.strand_width_mm;
    return o;
}

sim::Section section(const presets::PresetSet& ps) {
    return sim::section_from(ps.material.youngs_modulus_mpa, ps.material.poisson_ratio,
                             ps.process.strand_width_mm, ps.process.strand_height_mm);
}

namespace {

constexpr double CHANNEL_SECTION = 2;

// The process-derived part of the model options, leaving the caller's discretisation alone.
void derive(sim::ModelOptions& o, const design::Design& d, double sliding_gap_mm) {
    const presets::PresetSet& ps = d.presets;
    const double w = ps.process.strand_width_mm;
    o.sliding_gap_mm = sliding_gap_mm > 0 ? sliding_gap_mm : w;
    // The sliding limits where the printed channel meets what is fixed on its slider, from the
    // toolpath's own channel shapes (one source of truth); a given gap replaces them.
    o.uniform_sliding_gap = sliding_gap_mm > 0;
    // Over a channel's base its arch's bead bends with the strand it is fused to (in parallel:
    // twice the bending stiffness; the arch's truss action out of the plane is not counted).
    o.channel_section = CHANNEL_SECTION;
    std::vector<std::optional<presets::ChannelSide>> sides;
    for (const design::Pattern& p : d.patterns)
        sides.push_back(p.channel_long_side);
    o.feature_reach = [ps, sides](const design::StrandGraph& g) {
        std::vector<sim::CrossingReach> out;
        for (const gcode::FeatureReach& r : gcode::feature_reach(g, ps, sides))
            out.push_back({r.back, r.fwd, r.slide_room});
        return out;
    };
    o.fillet_mm = w;
    o.graph = graph_options(ps);
}

} // namespace

sim::ModelOptions model_options(const design::Design& d, double sliding_gap_mm) {
    sim::ModelOptions o;
    derive(o, d, sliding_gap_mm);
    return o;
}

design::StrandGraph strand_graph(const design::Design& d) {
    return design::build_strand_graph(d, graph_options(d.presets));
}

gcode::CompileResult compile(const design::Design& d, bool self_lint) {
    return gcode::compile_design(d, strand_graph(d), self_lint);
}

sim::ValidationReport validate(const design::Design& d, const design::StrandGraph& graph) {
    return sim::validate_design(d, graph, section(d.presets), model_options(d));
}

sim::HomogenizationResult preview(const design::Design& d, sim::HomogenizationOptions o,
                                  double sliding_gap_mm) {
    derive(o.model, d, sliding_gap_mm);
    return sim::homogenize(d, section(d.presets), o);
}

sim::SimulationResult simulate(const design::Design& d, const design::StrandGraph& graph,
                               const design::SimulationSpec& spec, sim::SimulationOptions o,
                               double sliding_gap_mm) {
    derive(o.model, d, sliding_gap_mm);
    return sim::simulate(graph, spec, section(d.presets), o);
}

} // namespace pdw::job

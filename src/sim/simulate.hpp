#pragma once
// `pdwcam simulate`: equilibrium of a patch under the design's boundary conditions and loads,
// in load steps, with the model chosen for the scene (planar when loads are in plane and the
// planar equilibrium is stable out of plane, else 3D).

#include "design/design.hpp"
#include "sim/continuation.hpp"
#include "sim/model.hpp"
#include "sim/newton.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pdw::sim {

struct SimulationOptions {
    ModelOptions model;
    /// Newton's options for the load steps; the saddle step follows the buckled branch to
    /// second order (NewtonOptions::second_order_escape).
    NewtonOptions newton = {.second_order_escape = true, .chord_above_flops_per_entry = 100};
    std::string file;              ///< design file, for messages
    int max_step_halvings = 8;     ///< in a row, on one load step
    int max_total_halvings = 40;   ///< over the whole run
    long max_total_iterations = 0; ///< Newton iterations over all steps (0: 10 x steps x max)
    double time_budget_s = 0;      ///< wall clock for the whole run (0: none)
    /// Times Newton's residual tolerance (min(1e-9 EA, 1e-7 of the loads)); the speed-accuracy
    /// study's knob.
    double tolerance_scale = 1;
    /// Called after every load step attempt with (load factor reached, Newton iterations so
    /// far); for a progress line.
    std::function<void(double, long)> progress;
    /// Keep the state after every converged load step (SimulationResult::step_states), for a
    /// series of files over the load (`simulate --pvd`).
    bool keep_step_states = false;
    /// Load steps may start from the tangent of the load path at the last converged state:
    /// the first of a run (no secant) where the tangent lowers the energy, the others where it
    /// starts lower than the secant (continuation.hpp: predict_step). Not where something
    /// slides (a sliding mechanism's tangent can lead onto another branch: measured on the
    /// squares Type 3 cell at finite strain).
    bool tangent_predictor = true;
    /// Where both the tangent and the secant predict a step, start from the lowest point of
    /// the plane they span (continuation.hpp: predict_step), where it is lower than either.
    bool combined_predictor = true;
    /// Where auto's planar path turns unstable, find the first unstable state's lowest mode on
    /// its out-of-plane block (the 3D Hessian is block diagonal there) for the 3D
    /// continuation's first step (NewtonOptions::saddle), instead of on the 3D Hessian.
    bool saddle_mode_from_block = true;
};

struct StepReport {
    double load_factor = 0;
    Predictor predictor = Predictor::None; ///< what the step started from
    NewtonReport newton;
};

struct SlideResult {
    int crossing_id = 0;
    std::string strand;
    double amount_mm = 0;
};

struct Reaction {
    std::string json_path;
    Vec3 force_n;
};

struct SimulationResult {
    bool converged = false;
    std::string reason;
    std::string model; ///< "planar" or "3d"
    std::string model_reason;
    double load_reached = 0; ///< load factor of the last converged step (1 when converged)
    long iterations = 0;     ///< Newton iterations over all steps
    double tolerance_n = 0;  ///< residual tolerance of the last step
    std::string stability;   ///< of the final state's Hessian
    std::size_t dofs = 0, free_dofs = 0;
    std::size_t nodes = 0, edges = 0, joints = 0, slides = 0;
    double max_edge_mm = 0;    ///< the discretisation used
    bool max_edge_auto = true; ///< chosen from the geometry (the design gave none)
    std::vector<StepReport> steps;
    std::array<double, TERM_COUNT> energy{};
    std::vector<SlideResult> sliding;
    std::vector<Reaction> reactions;
    double max_displacement_mm = 0;
    double seconds = 0;
    std::string ordering;
    std::unique_ptr<RodNetwork> network; ///< the final state, for pictures and files
    /// With SimulationOptions::keep_step_states: the full state of `network` after each
    /// converged load step on the way to the final state, in load order.
    struct StepState {
        double load_factor = 0;
        std::vector<double> q;                            ///< RodNetwork::state()
        std::vector<std::array<double, 3>> ref_t, ref_d1; ///< its reference frames
        std::vector<Joint> joints;                        ///< and joint frames
    };
    std::vector<StepState> step_states;
    SimulationResult();
    ~SimulationResult();
    SimulationResult(SimulationResult&&) noexcept;
    SimulationResult& operator=(SimulationResult&&) noexcept;
};

/// Solves the design's simulation block on its strand graph. Throws InputError for selectors
/// that select nothing or name unknown strands; non-convergence is reported in the result.
SimulationResult simulate(const design::StrandGraph& graph, const design::SimulationSpec& spec,
                          const Section& section, const SimulationOptions& options = {});

/// The default longest edge (mm) for a patch when the design gives none: 8 edges on the short
/// links between crossings, 40 on a strand that crosses nothing, within [0.05, 1] mm.
double auto_edge_length(const design::StrandGraph& graph);

/// Section from the design's material and process (printed strand width and height).
Section section_from(double youngs_modulus_mpa, double poisson, double width_mm, double height_mm);

} // namespace pdw::sim

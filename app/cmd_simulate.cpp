// `pdwcam simulate`: the design's simulation block solved to equilibrium.
#include "commands.hpp"
#include "core/error.hpp"
#include "job/job.hpp"
#include "sim/report.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <unistd.h>

namespace pdw::app {

namespace {

struct SimulateArgs {
    std::string design, json, svg, vtp, pvd, model;
    int steps = 0;
    int max_iterations = 300;
    double sliding_gap = 0;
    double time_limit = 0;
    bool quiet = false;
    design::PresetChoice presets;
    sim::LinearSolverKind linear_solver = sim::LinearSolverKind::CholmodSimplicial;
};

int run_simulate(const SimulateArgs& a) {
    design::Design d = design::load_design(a.design, a.presets);
    if (!d.simulation)
        throw InputError(a.design, "/simulation",
                         "no \"simulation\" block: give boundary conditions and loads "
                         "(\"fix\", \"displace\", \"forces\", \"axial_forces\"; see "
                         "docs/simulation.md)");
    design::SimulationSpec spec = *d.simulation;
    if (!a.model.empty())
        spec.model = model_kind(a.model);
    if (a.steps > 0)
        spec.steps = a.steps;
    sim::SimulationOptions so;
    so.file = a.design;
    so.newton.max_iterations = a.max_iterations;
    so.newton.linear_solver = a.linear_solver;
    so.time_budget_s = a.time_limit;
    so.keep_step_states = !a.pvd.empty();
    // A progress line on a terminal once the run has taken more than a second.
    const auto start = std::chrono::steady_clock::now();
    bool shown = false;
    if (!a.quiet && isatty(fileno(stderr)))
        so.progress = [&](double load, long iterations) {
            double el =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            if (el < 1)
                return;
            shown = true;
            std::fprintf(stderr, "\r  load %5.1f %%, %ld Newton iterations, %.0f s   ", 100 * load,
                         iterations, el);
        };
    const design::StrandGraph graph = job::strand_graph(d);
    sim::SimulationResult r = job::simulate(d, graph, spec, so, a.sliding_gap);
    if (shown)
        std::fprintf(stderr, "\n");
    warn_if_unprintable(d, a.design, a.quiet);
    if (!a.quiet || !r.converged)
        std::printf("%s: %s", d.name.c_str(), sim::simulation_summary(r).c_str());
    if (!r.converged) {
        std::fprintf(stderr, "pdwcam: simulation did not converge: %s (no files written)\n",
                     r.reason.c_str());
        return 1;
    }
    std::string svg = a.svg.empty() && a.json.empty() && a.vtp.empty() && a.pvd.empty()
                          ? default_output(a.design, ".sim.svg")
                          : a.svg;
    std::vector<std::pair<std::string, std::function<std::string()>>> files = {
        {a.json, [&] { return sim::simulation_json(r, d.name); }},
        {svg, [&] { return sim::simulation_svg(r, d.name + " - simulation"); }},
        {a.vtp, [&] { return sim::simulation_vtp(r); }}};
    if (!a.pvd.empty()) {
        // SERIES.pvd and SERIES-stepNNN.vtp beside it, one per converged load step.
        const std::filesystem::path pvd(a.pvd);
        std::vector<std::string> names;
        for (std::size_t i = 0; i < r.step_states.size(); ++i) {
            char num[40];
            std::snprintf(num, sizeof num, "-step%03zu.vtp", i + 1);
            names.push_back(pvd.stem().string() + num);
            const int step = static_cast<int>(i);
            files.push_back({(pvd.parent_path() / names.back()).string(),
                             [&r, step] { return sim::simulation_vtp(r, step); }});
        }
        files.push_back({a.pvd, [&r, names] { return sim::simulation_pvd(r, names); }});
    }
    write_outputs(files, a.quiet);
    return 0;
}

} // namespace

Command add_simulate(CLI::App& app) {
    auto a = std::make_shared<SimulateArgs>();
    CLI::App* sub = app.add_subcommand(
        "simulate", "Solve the design's \"simulation\" block (boundary conditions, loads) to "
                    "equilibrium and draw the deformed weave");
    sub->add_option("design", a->design, "Design file (JSON) with a simulation block")->required();
    sub->add_option("--json", a->json,
                    "Write positions, sliding, reactions, energies, iterations (JSON)");
    sub->add_option("-o,--svg", a->svg,
                    "Write top and side views, rest vs deformed (default <design>.sim.svg when "
                    "no other output is given)");
    sub->add_option("--vtp", a->vtp,
                    "Write VTK PolyData for ParaView (per edge: strand, energy; per point: "
                    "displacement, crossing type, slide, boundary condition, load)");
    sub->add_option("--pvd", a->pvd,
                    "Write a ParaView series over the load steps: FILE.pvd and FILE-stepNNN.vtp "
                    "beside it, one per converged step, the load factor as time");
    sub->add_option("--model", a->model, "auto (default), planar or 3d")
        ->check(CLI::IsMember({"auto", "planar", "3d"}));
    sub->add_option("--steps", a->steps, "Load steps (overrides the design's)")
        ->check(CLI::Range(1, 10000));
    sub->add_option("--sliding-gap", a->sliding_gap,
                    "One uniform closest distance of a channel to a fused crossing, channel, "
                    "corner or strand end on its slider, mm (default: where the printed parts "
                    "meet, from the toolpath's channel shapes)")
        ->check(CLI::Range(0.01, 20.0));
    sub->add_option("--max-iterations", a->max_iterations,
                    "Newton iterations per load step before giving up (default 300)")
        ->check(CLI::Range(1, 100000));
    add_linear_solver_option(sub, a->linear_solver);
    sub->add_option("--time-limit", a->time_limit,
                    "Stop (exit 1, nothing written) after this many seconds (default: none; the "
                    "number of Newton iterations over all steps is bounded anyway)")
        ->check(CLI::Range(0.0, 1e6));
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
    add_preset_options(sub, a->presets);
    return {sub, [a] { return run_simulate(*a); }};
}

} // namespace pdw::app

// `pdwcam preview`: the periodic cell homogenised, E(theta) and nu(theta).
#include "commands.hpp"
#include "job/job.hpp"
#include "sim/report.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <unistd.h>

namespace pdw::app {

namespace {

struct PreviewArgs {
    std::string design, json, svg, model = "auto", cell_bc = "uniaxial-stress";
    std::string slider_bumps = "slide";
    double strain = 0;
    double sliding_gap = 0;
    double time_limit = 0;
    int directions = 200;
    int tiles = 1;
    int stability_cells = 0;
    int jobs = 0;
    bool quiet = false, log_scale = false, no_symmetry = false;
    double anchor_spacing = 18;
    design::PresetChoice presets;
    sim::LinearSolverKind linear_solver = sim::LinearSolverKind::CholmodSimplicial;
};

int run_preview(const PreviewArgs& a) {
    design::Design d = design::load_design(a.design, a.presets);
    sim::HomogenizationOptions ho;
    ho.strain = a.strain;
    ho.directions = a.directions;
    ho.tiles = a.tiles;
    ho.model_kind = model_kind(a.model);
    ho.stability_tiles = a.stability_cells;
    sim::parse_macro_kinematics(a.cell_bc, ho.model.macro); // checked by the option
    ho.model.bump_limits = a.slider_bumps == "catch";
    ho.time_budget_s = a.time_limit;
    ho.threads = a.jobs;
    ho.use_symmetry = !a.no_symmetry;
    ho.anchor_spacing_deg = a.anchor_spacing;
    ho.newton.linear_solver = a.linear_solver;
    bool bar = a.strain != 0 && !a.quiet && isatty(fileno(stderr));
    if (bar)
        ho.progress = [](int done, int total) {
            int w = 40, f = w * done / total;
            std::fprintf(stderr, "\r  [%s%s] %d/%d directions", std::string(f, '#').c_str(),
                         std::string(w - f, ' ').c_str(), done, total);
            if (done == total)
                std::fprintf(stderr, "\n");
        };
    sim::HomogenizationResult r = job::preview(d, ho, a.sliding_gap);
    warn_if_unprintable(d, a.design, a.quiet);
    if (!a.quiet || !r.converged)
        std::printf("%s: %s", d.name.c_str(), sim::homogenization_summary(r).c_str());
    if (!r.converged) {
        std::fprintf(stderr, "pdwcam: preview: %s (no files written)\n", r.reason.c_str());
        return 1;
    }
    std::string svg =
        a.svg.empty() && a.json.empty() ? default_output(a.design, ".preview.svg") : a.svg;
    write_outputs({{a.json, [&] { return sim::homogenization_json(r, d.name); }},
                   {svg,
                    [&] {
                        return sim::homogenization_svg(r, d.name + " - predicted stiffness",
                                                       sim::PolarOptions{a.log_scale});
                    }}},
                  a.quiet);
    return 0;
}

} // namespace

Command add_preview(CLI::App& app) {
    auto a = std::make_shared<PreviewArgs>();
    CLI::App* sub = app.add_subcommand(
        "preview", "Predict the sheet's stiffness before printing: homogenise the periodic unit "
                   "cell, E(theta) and nu(theta) as a polar plot");
    sub->add_option("design", a->design, "Design file (JSON) with one periodic pattern")
        ->required();
    sub->add_option("--strain", a->strain,
                    "Applied uniaxial strain, e.g. 0.1 or 0.3 (default 0: small strain, the "
                    "tangent)")
        ->check(CLI::Range(-0.5, 1.0));
    sub->add_option("--directions", a->directions, "Directions over [0, 180) (default 200)")
        ->check(CLI::Range(1, 3600));
    sub->add_option("--tiles", a->tiles,
                    "Cells per side of the periodic domain (default 1: the unit cell; at most "
                    "16, 256 cells)")
        ->check(CLI::Range(1, 16));
    sub->add_option("--sliding-gap", a->sliding_gap,
                    "One uniform closest distance of a channel to a fused crossing, channel, "
                    "corner or strand end on its slider, mm (default: where the printed parts "
                    "meet, from the toolpath's channel shapes)")
        ->check(CLI::Range(0.01, 20.0));
    sub->add_option("--model", a->model,
                    "Finite strain: auto (default: planar, checked in 3D on the cell and on its "
                    "Bloch waves of 4 x 4 cells, 3D where unstable), planar, or 3d")
        ->check(CLI::IsMember({"auto", "planar", "3d"}));
    sub->add_option("--stability-cells", a->stability_cells,
                    "Finite strain, auto: the supercell (N x N cells) whose 3D modes are "
                    "checked besides the cell's, as Bloch waves of the cell where its stencils "
                    "allow (default 0: at least 4 lattice units of the pattern per side, 4 x 4 "
                    "cells of a 1 x 1 cell; larger finds longer buckling modes, at ~N^2 / 2 "
                    "factorisations of the cell per check)")
        ->check(CLI::Range(0, 8));
    sub->add_option("--cell-bc", a->cell_bc,
                    "Finite strain: how the periodic cell may deform besides the applied strain: "
                    "uniaxial-stress (default: lateral contraction and shear free, no shear "
                    "stress), long-strip (the load axis stays on its line, as between the grips "
                    "of a long strip) or authors (every periodic pair's stretch along the load "
                    "prescribed, as the paper's code: lines across the load cannot turn)")
        ->check(CLI::IsMember({"uniaxial-stress", "long-strip", "authors"}));
    sub->add_option("--slider-bumps", a->slider_bumps,
                    "Where a slider is printed coming down to the bed between its sliding "
                    "crossings: slide (default: it slides on as if straight; preview warns) or "
                    "catch (its ramp stops the channel once it reaches the bottom strand)")
        ->check(CLI::IsMember({"slide", "catch"}));
    add_linear_solver_option(sub, a->linear_solver);
    sub->add_option("-j,--jobs", a->jobs,
                    "Finite strain: directions solved at once, each on its own copy of the cell "
                    "(default 0: the machine's cores; the results do not depend on it)")
        ->check(CLI::Range(0, 256));
    sub->add_flag("--no-symmetry", a->no_symmetry,
                  "Finite strain: solve every direction, also those a mirror or turn of the cell "
                  "maps onto a solved one (by default they are given its mapped solution: the "
                  "same E and nu, the shear negated by a mirror; the JSON names the map)");
    sub->add_option("--anchor-spacing", a->anchor_spacing,
                    "Finite strain: directions loaded from rest at most this far apart (deg); "
                    "those between are continued at the full strain and kept where the chain "
                    "reaches the other end's equilibrium without a jump (else a chain from the "
                    "other end too, kept where the two agree, else loaded from rest; the "
                    "JSON's load_path says how many); default 18, 0: every direction loaded "
                    "from rest")
        ->check(CLI::Range(0.0, 180.0));
    sub->add_option("--time-limit", a->time_limit,
                    "Stop after this many seconds (exit 1, nothing written; the Newton "
                    "iterations over the sweep are bounded anyway)")
        ->check(CLI::Range(0.0, 1e6));
    sub->add_option("--json", a->json, "Write the unit cell and samples as JSON");
    sub->add_option("-o,--svg", a->svg,
                    "Write polar plots of E and nu (default <design>.preview.svg when no other "
                    "output is given)");
    sub->add_flag("--log", a->log_scale,
                  "Draw E(theta) on a logarithmic radius (up to four decades below its largest "
                  "value), so a small minimum stays visible next to a large maximum");
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
    add_preset_options(sub, a->presets);
    return {sub, [a] { return run_preview(*a); }};
}

} // namespace pdw::app

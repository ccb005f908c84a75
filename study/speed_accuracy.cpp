// The chart: each case's settings timed against a converged reference.
#include "core/geometry.hpp"
#include "job/job.hpp"
#include "runs.hpp"
#include "sim/linear_solver.hpp"
#include "sim/model.hpp"
#include "study.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pdw::study {

namespace {

using sim::LinearSolverKind;

/// What one setting changes: the preview's or the simulation's options.
struct Config {
    sim::HomogenizationOptions h;
    design::SimulationSpec spec;
    sim::SimulationOptions s;
};
struct Setting {
    std::string knob, label;
    bool is_default = false;
    std::function<void(Config&)> apply;
};

enum class Error { SameDirections, Interpolated, Displacement };

struct CaseDef {
    std::string id, title, metric;
    bool simulate = false;
    design::Design design;
    double strain = 0;          ///< preview
    double load = 1;            ///< simulate: scale on the design's loads
    std::vector<double> thetas; ///< preview: fixed directions (empty: the default sweep)
    Error error = Error::SameDirections;
    double analytic = -1;
    std::vector<Setting> settings;
    Setting reference;
    std::string reference_text;
};

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// Discretisation by edges per link: min_edges_per_link n with the longest edge 4 mm / n (the
// preview default is 16 edges per link and 0.25 mm, i.e. n = 16 on the 4 mm grid).
Setting edges_per_link(int n, bool is_default) {
    return {"discretisation", std::to_string(n) + " edges/link", is_default, [n](Config& c) {
                c.h.min_edges_per_link = n;
                c.h.max_edge_mm = 4.0 / n;
            }};
}
Setting check_resolution(double max_edge, int n, int directions, bool is_default,
                         const std::string& what) {
    return {"check resolution",
            what.empty() ? fmt(max_edge) + " mm, " + std::to_string(n) + " edges/link" : what,
            is_default, [=](Config& c) {
                c.h.max_edge_mm = max_edge;
                c.h.min_edges_per_link = n;
                if (directions > 0)
                    c.h.directions = directions;
            }};
}
Setting solver(LinearSolverKind k) {
    return {"linear solver", sim::linear_solver_name(k), k == LinearSolverKind::CholmodSimplicial,
            [k](Config& c) {
                c.h.newton.linear_solver = k;
                c.s.newton.linear_solver = k;
            }};
}
Setting model(design::SimModel m, const char* label) {
    return {"model", label, m == design::SimModel::Auto, [m](Config& c) {
                c.h.model_kind = m;
                c.spec.model = m;
            }};
}
Setting tolerance(double scale) {
    return {"tolerance", "x" + fmt(scale) + " residual tolerance", scale == 1, [scale](Config& c) {
                c.h.tolerance_scale = scale;
                c.s.tolerance_scale = scale;
            }};
}
Setting load_step(double max_step) {
    return {"load step", "steps of " + fmt(100 * max_step) + " %", false,
            [max_step](Config& c) { c.h.max_strain_step = max_step; }};
}
Setting directions(int n, bool is_default) {
    return {"directions", std::to_string(n) + " directions", is_default,
            [n](Config& c) { c.h.directions = n; }};
}
Setting edge_mm(double h, bool is_default) {
    return {"discretisation", fmt(h) + " mm edges", is_default,
            [h](Config& c) { c.spec.max_edge_mm = h; }};
}
Setting defaults() {
    return {"defaults", "pdwcam's defaults", true, [](Config&) {}};
}

std::vector<Setting> other_solvers() {
    return {solver(LinearSolverKind::CholmodSupernodal), solver(LinearSolverKind::EigenLdlt),
            solver(LinearSolverKind::ConjugateGradient)};
}

// Rigid-jointed square lattice at 45 degrees: E = 2 (EA/l) k / (1 + k), k = 12 EI / (EA l^2)
// (the frame's beam theory; tests/sim/test_homogenize.cpp).
double beam_e45(const design::Design& d, double pitch) {
    const sim::Section sec = job::section(d.presets);
    const double EA = sec.ea(), EI = sec.youngs_modulus_mpa * sec.i_in_plane();
    const double k = 12 * EI / (EA * pitch * pitch);
    return 2 * (EA / pitch) * k / (1 + k);
}

void append(std::vector<Setting>& a, std::vector<Setting> b) {
    for (auto& s : b)
        a.push_back(std::move(s));
}

// Every knob at finite strain but the defaults: edges per link, the model, the linear solver,
// the tolerance and the load step.
std::vector<Setting> finite_strain_knobs() {
    std::vector<Setting> k;
    for (int n : {4, 8, 32})
        k.push_back(edges_per_link(n, false));
    k.push_back(model(design::SimModel::Planar, "planar (no 3D check)"));
    k.push_back(model(design::SimModel::Full3D, "3d"));
    append(k, other_solvers());
    for (double t : {1e4, 1e2, 1e-2})
        k.push_back(tolerance(t));
    for (double st : {0.05, 0.1})
        k.push_back(load_step(st));
    return k;
}

/// A case with its identity, what its error measures and its design; the defaults are its
/// first point.
CaseDef make_case(std::string id, std::string title, std::string metric, design::Design d) {
    CaseDef c;
    c.id = std::move(id);
    c.title = std::move(title);
    c.metric = std::move(metric);
    c.design = std::move(d);
    c.settings = {defaults()};
    return c;
}

std::vector<CaseDef> cases(const StudyOptions& so) {
    const std::string ex = so.source_dir + "/examples/";
    std::vector<CaseDef> out;
    const bool tiny = so.tiny;
    std::vector<double> every15;
    for (int k = 0; k < 12; ++k)
        every15.push_back(15.0 * k);
    std::vector<double> every30;
    for (int k = 0; k < 6; ++k)
        every30.push_back(30.0 * k);

    // Fused grid cell at 45 degrees, small strain: the bending-dominated modulus.
    {
        CaseDef c =
            make_case("grid-fused-45-small", "fused grid cell (4 mm), E(45 deg), small strain",
                      "|E(45) - E_ref| / E_ref", design::load_design(ex + "grid-fused-20x20.json"));
        c.thetas = {45};
        c.analytic = beam_e45(c.design, 4);
        c.reference = edges_per_link(tiny ? 32 : 128, false);
        if (!tiny) {
            for (int n : {2, 4, 8, 32})
                c.settings.push_back(edges_per_link(n, false));
            c.settings.push_back(
                check_resolution(0.5, 8, 0, false, "main job's check (0.5 mm, 8 edges/link)"));
            append(c.settings, other_solvers());
        }
        out.push_back(std::move(c));
    }
    // The main job's quick check on a fine fused grid (1.6 mm pitch): its resolution.
    {
        CaseDef c = make_case("check-grid-fused-1.6",
                              "the main job's check: fused grid (1.6 mm), E(45 deg), small strain",
                              "|E(45) - E_ref| / E_ref",
                              design::parse_design(grid_json(1.6, "fused"), "grid-fused-1.6.json"));
        c.thetas = {45};
        c.analytic = beam_e45(c.design, 1.6);
        if (tiny) {
            c.settings = {check_resolution(0.5, 8, 0, true, "")};
            c.reference = check_resolution(0.05, 32, 0, false, "");
        } else {
            c.settings = {check_resolution(0.5, 8, 0, true, ""),
                          check_resolution(1, 2, 0, false, ""),
                          check_resolution(0.5, 4, 0, false, ""),
                          check_resolution(0.5, 12, 0, false, ""),
                          check_resolution(0.5, 16, 0, false, ""),
                          check_resolution(0.25, 16, 0, false, "preview (0.25 mm, 16 edges/link)"),
                          check_resolution(0.5, 32, 0, false, "")};
            c.reference = check_resolution(0.0125, 128, 0, false, "");
        }
        out.push_back(std::move(c));
    }
    // Squares and circles cells at small strain: the whole E(theta) sweep.
    for (const char* name : {"squares-type3", "circles-fused", "circles-sliding"}) {
        if (tiny && std::string(name) != "circles-sliding")
            continue;
        CaseDef c = make_case(
            std::string(name) + "-small", std::string(name) + " cell, E(theta), small strain",
            "max over theta |E - E_ref| / max E_ref (E interpolated at the reference's directions)",
            design::load_design(ex + name + ".json"));
        c.error = Error::Interpolated;
        c.reference = edges_per_link(tiny ? 32 : 64, false);
        if (!tiny) {
            for (int n : {2, 4, 8, 32})
                c.settings.push_back(edges_per_link(n, false));
            c.settings.push_back(check_resolution(
                0.5, 8, 36, false, "main job's check (0.5 mm, 8 edges/link, 36 directions)"));
            append(c.settings, other_solvers());
        }
        out.push_back(std::move(c));
    }
    // At 10 %: the grid at 45 degrees, and the cells at fixed directions.
    {
        CaseDef c =
            make_case("grid-fused-45-10", "fused grid cell (4 mm), E(45 deg), 10 % strain",
                      "|E(45) - E_ref| / E_ref", design::load_design(ex + "grid-fused-20x20.json"));
        c.strain = 0.1;
        c.thetas = {45};
        const int nref = tiny ? 32 : 64;
        c.reference = edges_per_link(nref, false);
        c.reference.apply = [nref](Config& cf) {
            cf.h.min_edges_per_link = nref;
            cf.h.max_edge_mm = 4.0 / nref;
            cf.h.tolerance_scale = 1e-3;
        };
        if (!tiny) {
            append(c.settings, finite_strain_knobs());
        }
        out.push_back(std::move(c));
    }
    for (const char* name : {"circles-fused", "circles-sliding", "squares-type3"}) {
        if (tiny)
            continue;
        const bool squares = std::string(name) == "squares-type3";
        CaseDef c;
        c.id = std::string(name) + "-10";
        c.design = design::load_design(ex + name + ".json");
        c.strain = 0.1;
        c.thetas = squares ? every30 : every15;
        c.title = std::string(name) + " cell, E(theta) at " + std::to_string(c.thetas.size()) +
                  " directions, 10 % strain";
        c.metric = "max over the directions |E - E_ref| / max E_ref";
        c.settings = {defaults()};
        if (squares) {
            // ~1 s per direction and load path: the knobs that matter, at fewer points.
            c.settings.push_back(edges_per_link(8, false));
            c.settings.push_back(model(design::SimModel::Planar, "planar (no 3D check)"));
            c.settings.push_back(solver(LinearSolverKind::EigenLdlt));
            c.settings.push_back(solver(LinearSolverKind::ConjugateGradient));
            c.settings.push_back(tolerance(1e3));
            for (double st : {0.05, 0.1})
                c.settings.push_back(load_step(st));
            c.reference = edges_per_link(32, false);
        } else {
            append(c.settings, finite_strain_knobs());
            c.reference = edges_per_link(48, false);
        }
        out.push_back(std::move(c));
    }
    // The number of directions at 10 % (each one a load path from rest; free at small strain).
    if (!tiny) {
        CaseDef c = make_case(
            "circles-sliding-10-directions",
            "circles-sliding cell, E(theta) sweep at 10 % strain: number of directions",
            "max over theta |E - E_ref| / max E_ref (E interpolated at the reference's 360 "
            "directions)",
            design::load_design(ex + "circles-sliding.json"));
        c.strain = 0.1;
        c.error = Error::Interpolated;
        for (int n : {6, 12, 24, 48})
            c.settings.push_back(directions(n, false));
        c.reference = directions(360, false);
        c.reference_text = "360 directions (and the lattice directions), default resolution";
        out.push_back(std::move(c));
    }
    // One simulate scene: the 8 x 8 fused grid pulled along its diagonal (the full pull is
    // ~10 % strain along the diagonal and buckles; 1 % of it stays planar).
    for (double load : {0.01, 1.0}) {
        if (tiny && load == 1.0)
            continue;
        CaseDef c;
        c.simulate = true;
        c.load = load;
        c.id = load == 1 ? "pull-fused-8x8" : "pull-fused-8x8-small";
        c.title = load == 1 ? "simulate: 8 x 8 fused grid pulled 3 mm along its diagonal (~10 %)"
                            : "simulate: 8 x 8 fused grid pulled 0.03 mm along its diagonal";
        c.metric = "max over the crossings |u - u_ref| / max |u_ref| (mirror image z -> -z "
                   "taken as the same state)";
        c.design = design::load_design(ex + "diagonal-pull-fused-8x8.json");
        c.error = Error::Displacement;
        c.settings = {defaults()};
        if (tiny) {
            c.reference = edge_mm(0.25, false);
        } else {
            for (double h : {1.0, 0.25})
                c.settings.push_back(edge_mm(h, false));
            c.settings.push_back(model(design::SimModel::Planar, "planar (no 3D check)"));
            c.settings.push_back(model(design::SimModel::Full3D, "3d"));
            append(c.settings, other_solvers());
            for (double t : {1e4, 1e2, 1e-2})
                c.settings.push_back(tolerance(t));
            c.reference = edge_mm(0.125, false);
            c.reference.apply = [](Config& cf) {
                cf.spec.max_edge_mm = 0.125;
                cf.s.tolerance_scale = 1e-3;
            };
        }
        out.push_back(std::move(c));
    }
    return out;
}

// No point may take longer than this (a slow setting is a finding, not a hang).
constexpr double POINT_BUDGET_S = 30;

Config base_config(const CaseDef& c) {
    Config cf;
    cf.h.time_budget_s = POINT_BUDGET_S;
    cf.s.time_budget_s = POINT_BUDGET_S;
    cf.h.strain = c.strain;
    cf.h.thetas_deg = c.thetas;
    if (c.design.simulation)
        cf.spec = *c.design.simulation;
    return cf;
}

Outcome run(const CaseDef& c, const Config& cf) {
    return c.simulate ? run_simulate(c.design, cf.spec, cf.s, c.load) : run_preview(c.design, cf.h);
}

double error_of(const CaseDef& c, const Outcome& a, const Outcome& ref) {
    switch (c.error) {
    case Error::SameDirections:
        return error_same_directions(a, ref);
    case Error::Interpolated:
        return error_interpolated(a, ref);
    case Error::Displacement:
        return error_displacement(a, ref);
    }
    return 0;
}

std::string reference_text(const CaseDef& c, const Config& cf) {
    if (!c.reference_text.empty())
        return c.reference_text;
    if (c.simulate)
        return fmt(cf.spec.max_edge_mm) + " mm edges, tolerance x" + fmt(cf.s.tolerance_scale);
    return std::to_string(cf.h.min_edges_per_link) + " edges/link (" + fmt(cf.h.max_edge_mm) +
           " mm), tolerance x" + fmt(cf.h.tolerance_scale);
}

} // namespace

std::vector<CaseResult> run_speed_accuracy(const StudyOptions& so) {
    std::vector<CaseResult> results;
    for (CaseDef& c : cases(so)) {
        if (!so.selected(c.id))
            continue;
        CaseResult cr;
        cr.id = c.id;
        cr.title = c.title;
        cr.metric = c.metric;
        cr.analytic_value = c.analytic;
        Config rc = base_config(c);
        c.reference.apply(rc);
        cr.reference = reference_text(c, rc);
        so.say(c.id + ": reference (" + cr.reference + ")");
        Outcome ref;
        cr.reference_time_s = timed([&] { return run(c, rc); }, ref);
        cr.reference_value = ref.value;
        if (!ref.converged) {
            cr.reference += " - did not converge: " + ref.reason;
            results.push_back(std::move(cr));
            continue;
        }
        // Round 1 runs every setting once (its outcome and first time); the further rounds
        // time them again in turn, so a burst of load on the shared machine, or the warm-up
        // of the first runs, falls on every setting alike rather than on one.
        std::vector<Config> cfgs;
        std::vector<std::vector<double>> times(c.settings.size());
        for (std::size_t i = 0; i < c.settings.size(); ++i) {
            const Setting& s = c.settings[i];
            cfgs.push_back(base_config(c));
            s.apply(cfgs.back());
            Point p;
            p.knob = s.knob;
            p.setting = s.label;
            p.is_default = s.is_default;
            Outcome o;
            times[i].push_back(timed([&] { return run(c, cfgs.back()); }, o));
            p.converged = o.converged;
            p.note = o.converged ? "" : o.reason;
            p.value = o.value;
            p.dofs = o.dofs;
            p.iterations = o.iterations;
            p.model = o.model;
            p.unchecked = s.knob == "model" && s.label.rfind("planar", 0) == 0 &&
                          (c.simulate || c.strain != 0);
            p.error = o.converged ? error_of(c, o, ref) : 1;
            if (c.analytic > 0 && o.converged)
                p.error_analytic = std::abs(o.value - c.analytic) / c.analytic;
            cr.points.push_back(std::move(p));
        }
        for (int round = 1; round < so.repeats; ++round)
            for (std::size_t i = 0; i < cfgs.size(); ++i) {
                const double first = times[i].front();
                if (first > 5.0)
                    continue; // one run over 5 s is its time
                // Runs of milliseconds: enough of them per round for 0.2 s over all rounds.
                const int k = std::clamp(
                    static_cast<int>(0.2 / (std::max(1, so.repeats - 1) * first)), 1, 100);
                for (int j = 0; j < k; ++j) {
                    Outcome o;
                    times[i].push_back(timed([&] { return run(c, cfgs[i]); }, o));
                }
            }
        for (std::size_t i = 0; i < cfgs.size(); ++i) {
            Point& p = cr.points[i];
            std::vector<double>& t = times[i];
            std::sort(t.begin(), t.end());
            p.time_s = t[t.size() / 2];
            if (t.size() == 1 && so.repeats > 1 && p.converged)
                p.note = "one run (over 5 s)";
            so.say("  " + p.knob + " / " + p.setting + ": " + fmt(p.time_s) + " s (" +
                   std::to_string(t.size()) + " runs), error " + fmt(p.error) +
                   (p.converged ? "" : " (not converged: " + p.note + ")"));
        }
        std::vector<Point> checked;
        std::size_t def_checked = 0;
        for (std::size_t i = 0; i < cr.points.size(); ++i) {
            if (cr.points[i].is_default) {
                cr.default_margin = front_margin(cr.points, i);
                def_checked = checked.size();
            }
            if (!cr.points[i].unchecked)
                checked.push_back(cr.points[i]);
        }
        if (!checked.empty())
            cr.default_margin_checked = front_margin(checked, def_checked);
        results.push_back(std::move(cr));
    }
    return results;
}

std::vector<std::size_t> pareto_front(const std::vector<Point>& points) {
    std::vector<std::size_t> front;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!points[i].converged)
            continue;
        bool dominated = false;
        for (std::size_t k = 0; k < points.size() && !dominated; ++k)
            dominated = k != i && points[k].converged && points[k].time_s <= points[i].time_s &&
                        points[k].error <= points[i].error &&
                        (points[k].time_s < points[i].time_s || points[k].error < points[i].error);
        if (!dominated)
            front.push_back(i);
    }
    return front;
}

double front_margin(const std::vector<Point>& points, std::size_t i) {
    constexpr double FLOOR = 1e-9;
    if (!points[i].converged)
        return 1e300;
    const double ti = points[i].time_s, ei = std::max(FLOOR, points[i].error);
    double margin = 1;
    for (std::size_t k = 0; k < points.size(); ++k) {
        if (k == i || !points[k].converged)
            continue;
        const double tk = std::max(points[k].time_s, 1e-12), ek = std::max(FLOOR, points[k].error);
        if (ek <= ei) // as accurate: how much faster
            margin = std::max(margin, ti / tk);
        if (tk <= ti) // as fast: how much more accurate
            margin = std::max(margin, ei / ek);
    }
    return margin;
}

} // namespace pdw::study

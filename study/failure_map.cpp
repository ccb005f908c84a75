// Where methods fail: the hard cases under plain Newton and each strategy added in turn, and
// the model each scene needs.
#include "core/error.hpp"
#include "core/geometry.hpp"
#include "job/job.hpp"
#include "runs.hpp"
#include "sim/network.hpp"
#include "study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pdw::study {

namespace {

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string short_num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}
// An error message without its file name, up to its first ';' or the end.
std::string first_sentence(const std::string& m) {
    std::string s = m;
    if (auto colon = s.find(".json: "); colon != std::string::npos)
        s = s.substr(colon + 7);
    if (auto semi = s.find("; "); semi != std::string::npos)
        s = s.substr(0, semi);
    return s;
}

struct Hard {
    std::string id, title;
    design::Design design;
    bool simulate = true;
    double strain = 0;
    std::vector<double> thetas;
};

// A clamped-free column 20 mm long pushed axially at `factor` times its critical load
// P_cr = pi^2 EI / (2L)^2 (the material's E; 0.5 mm round strand).
design::Design column(double factor) {
    auto probe = design::parse_design(
        R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "c", "points": [[0, 0], [1, 0]]}]})",
        "column.json");
    const sim::Section sec = job::section(probe.presets);
    const double L = 20, EI = sec.youngs_modulus_mpa * sec.i_in_plane();
    const double pcr = PI * PI * EI / (4 * L * L);
    return design::parse_design(
        R"({"pdwcam": 1, "name": "euler-column", "patterns": [{"type": "curve", "id": "col",
          "interpolation": "polyline", "points": [[-0.25, 0], [20, 0]]}],
          "simulation": {"max_edge_mm": 0.5, "steps": 5, "model": "3d",
            "fix": [{"region": {"min_mm": [-1, -1], "max_mm": [0, 1]}}],
            "axial_forces": [{"strand": "col", "end": "end", "force_N": )" +
            num(-factor * pcr) + R"(, "guided": false}]}})",
        "euler-column.json");
}

// A fused cross whose three held ends are moved where a rigid turn by `deg` about the in-plane
// diagonal takes them (Rodrigues' formula).
design::Design turned_joint(double deg) {
    const double a = deg * PI / 180, s2 = std::sqrt(0.5);
    const Vec3 n{s2, s2, 0};
    auto moved = [&](double x, double y) {
        const Vec3 p{x, y, 0};
        const double nd = n.x * p.x + n.y * p.y + n.z * p.z;
        const Vec3 cr{n.y * p.z - n.z * p.y, n.z * p.x - n.x * p.z, n.x * p.y - n.y * p.x};
        const Vec3 r{p.x * std::cos(a) + cr.x * std::sin(a) + n.x * nd * (1 - std::cos(a)),
                     p.y * std::cos(a) + cr.y * std::sin(a) + n.y * nd * (1 - std::cos(a)),
                     p.z * std::cos(a) + cr.z * std::sin(a) + n.z * nd * (1 - std::cos(a))};
        return "[" + num(r.x - x) + ", " + num(r.y - y) + ", " + num(r.z) + "]";
    };
    return design::parse_design(
        R"({"pdwcam": 1, "name": "joint-turned", "connections": {"default": "fused"},
          "patterns": [
            {"type": "curve", "id": "h", "interpolation": "polyline", "points": [[-12, 0], [8, 0]]},
            {"type": "curve", "id": "v", "interpolation": "polyline", "points": [[0, -8], [0, 8]]}],
          "simulation": {"steps": 24, "max_edge_mm": 0.5, "displace": [
            {"at_mm": [0, 8], "by_mm": )" +
            moved(0, 8) + R"(}, {"at_mm": [0, -8], "by_mm": )" + moved(0, -8) +
            R"(}, {"at_mm": [-12, 0], "by_mm": )" + moved(-12, 0) + "}]}}",
        "joint-turned.json");
}

// One strand through three bars, pulled 3.5 mm: its far end reaches the last channel.
design::Design into_limit() {
    return design::parse_design(
        R"({"pdwcam": 1, "name": "into-the-sliding-limit", "patterns": [
          {"type": "grid", "id": "bars", "rows": 0, "columns": 3, "pitch_mm": 4, "overhang_mm": 6},
          {"type": "curve", "id": "slider", "interpolation": "polyline",
           "points": [[-7, 0], [7, 0]], "connections": {"default": "sliding", "slider": "self"}}],
          "simulation": {"steps": 4, "max_edge_mm": 0.5,
            "fix": [{"region": {"min_mm": [-5, -6.1], "max_mm": [5, -5.9]}},
                    {"region": {"min_mm": [-5, 5.9], "max_mm": [5, 6.1]}}],
            "displace": [{"at_mm": [-7, 0], "by_mm": [-3.5, 0]}]}})",
        "into-the-sliding-limit.json");
}

std::vector<Hard> hard_cases(const StudyOptions& so) {
    const std::string ex = so.source_dir + "/examples/";
    std::vector<Hard> h;
    auto scene = [&](std::string id, std::string title, design::Design d) {
        Hard c;
        c.id = std::move(id);
        c.title = std::move(title);
        c.design = std::move(d);
        h.push_back(std::move(c));
    };
    scene("mechanism", "sliding grid 8 x 8 pulled along its diagonal (a mechanism)",
          design::load_design(ex + "diagonal-pull-sliding-8x8.json"));
    scene("must-buckle", "fused grid 8 x 8 pulled along its diagonal (must buckle)",
          design::load_design(ex + "diagonal-pull-fused-8x8.json"));
    scene("sliding-limit", "a strand pulled 3.5 mm into its sliding limit", into_limit());
    scene("euler-column", "Euler column at 1.2 P_cr (clamped-free, 20 mm)", column(1.2));
    scene("joint-120", "a fused joint turned 120 deg", turned_joint(120));
    if (so.tiny)
        return {h[2]};
    Hard t2{"squares-type2-30",
            "squares Type 2 at 30 % (0 and 90 deg)",
            design::load_design(ex + "squares-type2.json"),
            false,
            0.3,
            {0, 90}};
    h.push_back(std::move(t2));
    Hard cs{"circles-sliding-10",
            "sliding circles at 10 % (0, 45, 90, 135 deg)",
            design::load_design(ex + "circles-sliding.json"),
            false,
            0.1,
            {0, 45, 90, 135}};
    h.push_back(std::move(cs));
    return h;
}

// What a failure reason says, in a few words.
std::string cause_of(const std::string& r) {
    struct Key {
        const char* find;
        const char* say;
    };
    static const Key keys[] = {
        {"not positive definite (plain Newton", "indefinite Hessian (plain Newton stops)"},
        {"not positive definite (Newton without", "indefinite Hessian (no regularisation)"},
        {"negative curvature", "indefinite (CG met negative curvature)"},
        {"stationary but unstable", "stopped at a saddle (the unbuckled state)"},
        {"not a descent direction", "step not a descent direction"},
        {"line search found no decrease", "line search found no decrease"},
        {"not finite", "energy not finite (a rod collapsed)"},
        {"turns inside out", "cell turned inside out"},
        {"no convergence in", "iteration limit (no convergence)"},
        {"budget", "work budget spent"},
        {"stays indefinite", "indefinite under regularisation"},
    };
    for (const auto& k : keys)
        if (r.find(k.find) != std::string::npos)
            return k.say;
    return r.substr(0, 60);
}

// The ladder's rungs as changes to the options: every rung but the last takes the whole load
// in one step with no step halving.
void rung(int k, sim::SimulationOptions& so, design::SimulationSpec& spec,
          sim::HomogenizationOptions& ho) {
    if (k < 4) {
        spec.steps = 1;
        so.max_step_halvings = 0;
        ho.strain_steps = 1;
        ho.max_step_halvings = 0;
    }
    for (sim::NewtonOptions* n : {&so.newton, &ho.newton}) {
        n->naive = k == 0;
        n->regularize = k >= 2;
        n->max_perturbations = k >= 3 ? n->max_perturbations : 0;
    }
}

} // namespace

std::vector<std::string> ladder_names() {
    return {"plain Newton", "+ line search", "+ dynamic regularisation",
            "+ negative-curvature steps", "+ load stepping (pdwcam)"};
}

std::vector<FailureRow> run_failure_map(const StudyOptions& so) {
    std::vector<FailureRow> rows;
    for (Hard& h : hard_cases(so)) {
        if (!so.selected(h.id))
            continue;
        FailureRow row;
        row.id = h.id;
        row.title = h.title;
        const int rungs = static_cast<int>(ladder_names().size());
        std::vector<Outcome> outcomes;
        for (int k = 0; k < rungs; ++k) {
            sim::SimulationOptions sopt;
            sim::HomogenizationOptions ho;
            design::SimulationSpec spec =
                h.design.simulation ? *h.design.simulation : design::SimulationSpec{};
            ho.strain = h.strain;
            ho.thetas_deg = h.thetas;
            rung(k, sopt, spec, ho);
            Outcome o;
            LadderResult lr;
            lr.time_s = timed(
                [&] {
                    return h.simulate ? run_simulate(h.design, spec, sopt)
                                      : run_preview(h.design, ho);
                },
                o);
            lr.converged = o.converged;
            lr.iterations = o.iterations;
            lr.cause = o.converged ? "" : cause_of(o.reason);
            so.say("  " + h.id + " / " + ladder_names()[static_cast<std::size_t>(k)] + ": " +
                   (o.converged ? "converged" : "failed: " + o.reason));
            row.rungs.push_back(lr);
            outcomes.push_back(std::move(o));
        }
        // Converged to the same state as the whole ladder (a mechanism or a buckled state
        // may be reached on another branch when the load comes in one step)?
        const Outcome& ours = outcomes.back();
        for (std::size_t k = 0; k + 1 < outcomes.size(); ++k)
            if (outcomes[k].converged && ours.converged)
                row.rungs[k].difference = h.simulate ? error_displacement(outcomes[k], ours)
                                                     : error_same_directions(outcomes[k], ours);
        rows.push_back(std::move(row));
    }
    // The geometry code on nearly tangent circles: crossings that merge as the overlap goes to
    // zero (no Newton here; what the strand graph does).
    if (so.selected("tangent")) {
        FailureRow row;
        row.id = "tangent";
        row.title = "nearly tangent circles (geometry: crossing detection)";
        std::string note;
        for (double overlap : {0.2, 0.05, 1e-3, 1e-6}) {
            const std::string json =
                R"({"pdwcam": 1, "patterns": [{"type": "circles", "id": "c", "rows": 1,
                  "columns": 2, "radius_mm": 8, "overlap": )" +
                num(overlap) + R"(, "connections": {"default": "fused"}}]})";
            std::string what;
            auto t0 = std::chrono::steady_clock::now();
            try {
                auto d = design::parse_design(json, "tangent.json");
                auto g = job::strand_graph(d);
                what = std::to_string(g.crossings.size()) + " crossing(s)";
                try {
                    job::compile(d);
                    what += ", compiles";
                } catch (const InputError& e) {
                    what += ", refused by the planner: " + first_sentence(e.what());
                }
            } catch (const InputError& e) {
                what = "refused: " + first_sentence(e.what());
            }
            const double t =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            note += (note.empty() ? "" : "; ") + std::string("overlap ") + short_num(overlap) +
                    ": " + what + " (" + std::to_string(static_cast<int>(1000 * t)) + " ms)";
        }
        row.note = note;
        so.say("  tangent: " + note);
        rows.push_back(std::move(row));
    }
    return rows;
}

std::vector<ModelRow> run_model_choice(const StudyOptions& so) {
    std::vector<ModelRow> rows;
    const std::string ex = so.source_dir + "/examples/";
    std::vector<std::string> sims = {"actuation", "diagonal-pull-fused-8x8",
                                     "diagonal-pull-sliding-8x8"};
    std::vector<std::string> cells = {"fig4-cell-one-fused",
                                      "fig4-cell-two-fused-row",
                                      "fig4-cell-two-fused-column",
                                      "fig4-cell-two-fused-diagonal",
                                      "fig4-cell-three-fused",
                                      "grid-fused-20x20",
                                      "grid-sliding-20x20",
                                      "squares-type1",
                                      "squares-type2",
                                      "squares-type3",
                                      "squares-type4",
                                      "circles-fused",
                                      "circles-sliding"};
    if (so.tiny) {
        sims = {"diagonal-pull-sliding-8x8"};
        cells = {"fig4-cell-one-fused"};
    }
    // The row's note says what did not converge; a progress line; into the table.
    auto finish = [&](ModelRow& row, const Outcome& chosen, const Outcome& full) {
        if (!chosen.converged || !full.converged)
            row.note += "; not converged: " + (chosen.converged ? full.reason : chosen.reason);
        so.say("  " + row.id + ": " + row.chosen + ", difference " +
               std::to_string(row.difference_same) + " (same resolution), " +
               std::to_string(row.difference) + " (fine)");
        rows.push_back(std::move(row));
    };
    for (const auto& name : sims) {
        if (!so.selected(name))
            continue;
        design::Design d = design::load_design(ex + name + ".json");
        ModelRow row;
        row.id = name;
        row.title = "simulate " + name;
        Outcome chosen, full;
        row.time_s = timed([&] { return run_simulate(d, *d.simulation, {}); }, chosen);
        design::SimulationSpec spec = *d.simulation;
        spec.model = design::SimModel::Full3D;
        const design::StrandGraph graph = job::strand_graph(d);
        spec.max_edge_mm =
            0.5 * (spec.max_edge_mm > 0 ? spec.max_edge_mm : sim::auto_edge_length(graph));
        row.full_time_s = timed([&] { return run_simulate(d, spec, {}); }, full);
        design::SimulationSpec same = *d.simulation;
        same.model = design::SimModel::Full3D;
        Outcome same_res;
        timed([&] { return run_simulate(d, same, {}); }, same_res);
        row.difference_same =
            chosen.converged && same_res.converged ? error_displacement(chosen, same_res) : 1;
        row.chosen = chosen.model;
        row.dofs = chosen.dofs;
        row.sliding = chosen.sliding;
        row.joints = chosen.joints;
        row.difference = chosen.converged && full.converged ? error_displacement(chosen, full) : 1;
        row.note = "full: 3d at " + std::to_string(spec.max_edge_mm).substr(0, 5) +
                   " mm edges (half the chosen)";
        finish(row, chosen, full);
    }
    // The cells at 10 % (the paper's operating point) at 0, 45 and 90 deg: auto against 3D on
    // the same resolution and stability supercell.
    for (const auto& name : cells) {
        if (!so.selected(name))
            continue;
        design::Design d = design::load_design(ex + name + ".json");
        sim::HomogenizationOptions ho;
        ho.strain = 0.1;
        // The squares in 3D (on 2 x 2 cells throughout) take ~40 s per direction: one each.
        const bool squares = name.rfind("squares", 0) == 0;
        ho.thetas_deg = squares ? std::vector<double>{45} : std::vector<double>{0, 45, 90};
        ho.time_budget_s = 120;
        ModelRow row;
        row.id = name;
        row.title = "preview " + name + " at 10 % (" + (squares ? "45 deg" : "0, 45, 90 deg") + ")";
        Outcome chosen, full;
        row.time_s = timed([&] { return run_preview(d, ho); }, chosen);
        ho.model_kind = design::SimModel::Full3D;
        row.full_time_s = timed([&] { return run_preview(d, ho); }, full);
        row.chosen = chosen.model;
        row.dofs = chosen.dofs;
        row.sliding = chosen.sliding;
        row.joints = chosen.joints;
        row.difference_same =
            chosen.converged && full.converged ? error_same_directions(chosen, full) : 1;
        row.difference = -1;
        row.note = "3d on the stability supercell at the same resolution (finer: see the chart)";
        finish(row, chosen, full);
    }
    return rows;
}

} // namespace pdw::study

#include "sim/simulate.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "sim/continuation.hpp"
#include "sim/network.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

namespace pdw::sim {

SimulationResult::SimulationResult() = default;
SimulationResult::~SimulationResult() = default;
SimulationResult::SimulationResult(SimulationResult&&) noexcept = default;
SimulationResult& SimulationResult::operator=(SimulationResult&&) noexcept = default;

double auto_edge_length(const design::StrandGraph& graph) {
    // Links between consecutive crossings (and from a crossing to an end) carry the bending;
    // 8 edges on the shortest typical link keep bending-dominated errors near 3 % (the error
    // falls as 1/n^2); a strand that crosses nothing is one beam, resolved by 40 edges. Never
    // coarser than 1 mm, never finer than 0.05 mm.
    std::vector<double> links;
    double free_beam = 1e300;
    for (std::size_t si = 0; si < graph.strands.size(); ++si) {
        const auto& st = graph.strands[si];
        std::vector<double> s;
        for (auto [c, side] : graph.along[si])
            s.push_back(graph.crossings[c].s[side]);
        std::sort(s.begin(), s.end());
        if (s.empty()) {
            free_beam = std::min(free_beam, st.length / 40);
            continue;
        }
        for (std::size_t k = 0; k + 1 < s.size(); ++k)
            if (s[k + 1] - s[k] > 1e-9)
                links.push_back(s[k + 1] - s[k]);
        if (st.closed && s.size() > 1)
            links.push_back(s.front() + st.length - s.back());
    }
    double h = 1.0;
    if (!links.empty()) {
        // The 10th percentile: the short links that matter, not a stray near-tangent pair.
        std::sort(links.begin(), links.end());
        h = std::min(h, links[links.size() / 10] / 8);
    }
    h = std::min(h, free_beam);
    return std::clamp(h, 0.05, 1.0);
}

Section section_from(double e, double nu, double w, double h) {
    Section s;
    s.youngs_modulus_mpa = e;
    s.poisson = nu;
    s.width_mm = w;
    s.height_mm = h;
    return s;
}

namespace {

std::vector<int> select_nodes(const RodNetwork& net, const design::NodeSelector& sel,
                              const std::string& file) {
    std::vector<int> out;
    const auto& nodes = net.nodes();
    const auto& g = net.graph();
    // The strand filter: strand ids or pattern ids.
    std::vector<char> strand_ok(g.strands.size(), sel.strands.empty() ? 1 : 0);
    for (std::size_t k = 0; k < sel.strands.size(); ++k) {
        bool found = false;
        std::vector<std::string> ids;
        for (std::size_t i = 0; i < g.strands.size(); ++i) {
            const std::string& id = g.strands[i].id;
            ids.push_back(id);
            std::string pattern = id.substr(0, id.find('.'));
            if (id == sel.strands[k] || pattern == sel.strands[k]) {
                strand_ok[i] = 1;
                found = true;
            }
        }
        if (!found) {
            std::string hint = nearest_word(sel.strands[k], ids);
            throw InputError(file, sel.json_path + "/strands/" + std::to_string(k),
                             "no strand or pattern \"" + sel.strands[k] + "\"" +
                                 (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)"));
        }
    }
    auto on_selected_strand = [&](std::size_t i) {
        const Node& n = nodes[i];
        if (n.crossing < 0)
            return strand_ok[n.strand] != 0;
        const auto& c = g.crossings[n.crossing];
        return strand_ok[c.strand[0]] != 0 || strand_ok[c.strand[1]] != 0;
    };
    if (sel.region) {
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (sel.region->contains({nodes[i].rest.x, nodes[i].rest.y}, -1e-6) &&
                on_selected_strand(i))
                out.push_back(static_cast<int>(i));
        if (out.empty())
            throw InputError(file, sel.json_path + "/region",
                             "selects no node of the model (the box " +
                                 format_point({sel.region->x_min, sel.region->y_min}) + " to " +
                                 format_point({sel.region->x_max, sel.region->y_max}) +
                                 " mm contains no strand point)");
    } else {
        double best = 1e300;
        int bi = -1;
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            if (!on_selected_strand(i))
                continue;
            double d = std::hypot(nodes[i].rest.x - sel.at_mm->x, nodes[i].rest.y - sel.at_mm->y);
            if (d < best) {
                best = d;
                bi = static_cast<int>(i);
            }
        }
        if (bi < 0 || best > 2.0)
            throw InputError(file, sel.json_path + "/at_mm",
                             "no strand point within 2 mm of " + format_point(*sel.at_mm) + " mm");
        out.push_back(bi);
    }
    return out;
}

struct Scene {
    std::vector<char> fixed;    ///< full DoFs held by the boundary conditions
    std::vector<double> target; ///< displacement at full load, per full DoF
    std::vector<double> load;   ///< external load at full load
    bool in_plane = true;
    double load_scale = 0; ///< largest load component (N)
};

Scene make_scene(RodNetwork& net, const design::SimulationSpec& spec, const std::string& file) {
    Scene sc;
    std::size_t n = net.dof_count();
    sc.fixed.assign(n, 0);
    sc.target.assign(n, 0.0);
    sc.load.assign(n, 0.0);
    std::vector<char> node_fixed(net.nodes().size(), 0);
    auto fix_node = [&](int node, bool rotations) {
        for (int c = 0; c < 3; ++c)
            sc.fixed[3 * node + c] = 1;
        node_fixed[node] = 1;
        int j = net.nodes()[node].joint;
        if (rotations && j >= 0)
            for (int c = 0; c < 3; ++c)
                sc.fixed[net.dof_joint(j) + c] = 1;
    };
    std::vector<char> rot_node(net.nodes().size(), 0);
    for (const auto& f : spec.fix)
        for (int node : select_nodes(net, f.where, file)) {
            fix_node(node, f.rotations);
            rot_node[node] = f.rotations ? 1 : rot_node[node];
        }
    for (const auto& d : spec.displace) {
        for (int node : select_nodes(net, d.where, file)) {
            fix_node(node, true);
            rot_node[node] = 1;
            sc.target[3 * node] = d.by_mm.x;
            sc.target[3 * node + 1] = d.by_mm.y;
            sc.target[3 * node + 2] = d.by_mm.z;
        }
        if (d.by_mm.z != 0)
            sc.in_plane = false;
    }
    if (spec.fix.empty() && spec.displace.empty())
        throw InputError(file, spec.json_path,
                         "nothing is held (no \"fix\" or \"displace\"): the loads would move "
                         "the weave as a rigid body; fix a region, e.g. \"fix\": [{\"region\": "
                         "{\"min_mm\": [x, y], \"max_mm\": [x, y]}}]");
    // Twists of edges held at both ends (a clamp).
    int e = 0;
    for (const auto& rod : net.rods())
        for (std::size_t k = 0; k + 1 < rod.v.size(); ++k, ++e)
            if (rot_node[rod.v[k].node] && rot_node[rod.v[k + 1].node])
                sc.fixed[net.dof_twist(e)] = 1;
    for (const auto& f : spec.forces) {
        auto nodes = select_nodes(net, f.where, file);
        double share = 1.0 / static_cast<double>(nodes.size());
        for (int node : nodes) {
            sc.load[3 * node] += share * f.force_n.x;
            sc.load[3 * node + 1] += share * f.force_n.y;
            sc.load[3 * node + 2] += share * f.force_n.z;
        }
        if (f.force_n.z != 0)
            sc.in_plane = false;
        sc.load_scale = std::max(
            {sc.load_scale, std::abs(f.force_n.x), std::abs(f.force_n.y), std::abs(f.force_n.z)});
    }
    for (const auto& a : spec.axial_forces) {
        const design::StrandGraph& g = net.graph();
        int strand = -1;
        std::vector<std::string> ids;
        for (std::size_t i = 0; i < g.strands.size(); ++i) {
            ids.push_back(g.strands[i].id);
            if (g.strands[i].id == a.strand)
                strand = static_cast<int>(i);
        }
        if (strand < 0) {
            std::string hint = nearest_word(a.strand, ids);
            throw InputError(file, a.json_path + "/strand",
                             "no strand \"" + a.strand + "\"" +
                                 (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)"));
        }
        if (g.strands[strand].closed)
            throw InputError(file, a.json_path + "/strand",
                             "strand \"" + a.strand + "\" is closed: it has no end to load");
        for (const auto& rod : net.rods()) {
            if (rod.strand != strand)
                continue;
            const RodVertex& end = a.at_start ? rod.v.front() : rod.v.back();
            const RodVertex& next = a.at_start ? rod.v[1] : rod.v[rod.v.size() - 2];
            Vec3 pe = net.vertex_position(end), pn = net.vertex_position(next);
            double dx = pe.x - pn.x, dy = pe.y - pn.y, l = std::hypot(dx, dy);
            sc.load[3 * end.node] += a.force_n * dx / l;
            sc.load[3 * end.node + 1] += a.force_n * dy / l;
            if (a.guided) {
                int lateral = std::abs(dx) > 0.999 * l ? 1 : std::abs(dy) > 0.999 * l ? 0 : -1;
                if (lateral < 0)
                    throw InputError(file, a.json_path + "/guided",
                                     "a guided end must run along x or y (this one runs at " +
                                         format_fixed(std::atan2(dy, dx) * 180 / PI, 1) +
                                         " deg); set \"guided\": false or push it with a "
                                         "prescribed displacement");
                for (const RodVertex* v : {&end, &next}) {
                    sc.fixed[3 * v->node + lateral] = 1;
                    sc.fixed[3 * v->node + 2] = 1;
                }
            }
        }
        sc.load_scale = std::max(sc.load_scale, std::abs(a.force_n));
    }
    return sc;
}

// Full-DoF free mask for a model: the scene's fixed DoFs, plus out-of-plane DoFs when planar.
std::vector<char> free_mask(const RodNetwork& net, const Scene& sc, bool planar) {
    std::vector<char> free(net.dof_count(), 1);
    for (std::size_t i = 0; i < free.size(); ++i) {
        if (sc.fixed[i])
            free[i] = 0;
        DofKind k = net.kind(i);
        if (planar && (k == DofKind::Z || k == DofKind::Twist || k == DofKind::JointX ||
                       k == DofKind::JointY))
            free[i] = 0;
    }
    return free;
}

struct RunOutcome {
    bool ok = false;
    std::string reason;
    double load = 0; ///< load factor reached (below 1 with ok when `keep_going` ended the run)
};

struct Checkpoint {
    double load;
    RodNetwork::Snapshot state;
};

// The held DoFs and the dead loads at load factor `lam`.
void apply_load(RodNetwork& net, const Scene& sc, double lam) {
    auto& q = net.state();
    for (std::size_t i = 0; i < q.size(); ++i) {
        if (sc.fixed[i] && i < 3 * net.nodes().size()) {
            const Vec3& r = net.nodes()[i / 3].rest;
            q[i] = (i % 3 == 0 ? r.x : i % 3 == 1 ? r.y : r.z) + lam * sc.target[i];
        }
        net.loads()[i] = lam * sc.load[i];
    }
}

// Load steps from `lam0` to 1: each starts from a secant prediction, is retried once from the
// last state, then halved (at most max_step_halvings times in a row; steps grow back after a
// success). The state after each converged step goes to `checkpoints` when given. The first
// step starts from `first_guess` when given (the net's state stays the converged one at lam0:
// failures and the secant go back to it); `keep_going`, after each converged step, can end the
// run early.
RunOutcome run_steps(RodNetwork& net, const Scene& sc, int steps, double lam0,
                     const SimulationOptions& o, NewtonSolver& solver,
                     std::vector<StepReport>& reports, std::vector<Checkpoint>* checkpoints,
                     WorkBudget& budget, int& total_halvings,
                     const RodNetwork::Snapshot* first_guess = nullptr,
                     const std::function<bool()>& keep_going = {},
                     const Stability* first_saddle = nullptr) {
    double lam = lam0, dlam = 1.0 / steps;
    const double min_step = 1.0 / (steps * std::ldexp(1.0, o.max_step_halvings));
    int halvings = 0;
    NewtonOptions no = o.newton;
    no.budget = &budget;
    int last_rung = -1;
    no.regularisation_memory = &last_rung;
    // Each step from the secant through the last two converged steps or the tangent,
    // whichever starts lower (continuation.hpp); the first step of a run (no secant) from the
    // tangent.
    RodNetwork::Snapshot prev;
    double prev_lam = -1;
    bool predict = true;
    auto percent = [](double f) { return format_number(100 * f, 2) + " %"; };
    while (lam < 1 - 1e-12) {
        double next = std::min(1.0, lam + dlam);
        auto snap = net.snapshot();
        bool guessed = false;
        if (first_guess) {
            net.restore(*first_guess);
            first_guess = nullptr;
            guessed = true;
        }
        const bool secant = predict && prev_lam >= 0 && lam > prev_lam;
        const bool tangent = predict && !guessed && o.tangent_predictor && net.slides().empty();
        Predictor used = Predictor::None;
        if (secant || tangent)
            used = predict_step(
                net, secant ? &prev : nullptr, secant ? (next - lam) / (lam - prev_lam) : 0,
                tangent ? &solver : nullptr, o.newton.linear_solver,
                [&](double l) { apply_load(net, sc, l); }, lam, next, o.combined_predictor);
        const bool predicted = used != Predictor::None;
        apply_load(net, sc, next);
        StepReport rep;
        rep.load_factor = next;
        rep.predictor = used;
        NewtonOptions step_options = no;
        if (guessed)
            step_options.saddle = first_saddle; // the first guess's mode, when known
        rep.newton = solver.solve(net, step_options);
        reports.push_back(rep);
        if (o.progress)
            o.progress(rep.newton.converged ? next : lam, budget.used);
        if (rep.newton.converged) {
            prev = std::move(snap);
            prev_lam = lam;
            lam = next;
            predict = true;
            halvings = 0;                           // consecutive failures of one step count
            dlam = std::min(2 * dlam, 1.0 / steps); // grow back after a halving
            if (checkpoints)
                checkpoints->push_back({lam, net.snapshot()});
            if (keep_going && lam < 1 - 1e-12 && !keep_going())
                return {true, "", lam};
            continue;
        }
        net.restore(snap);
        std::string stop = "stopped at " + percent(lam) + " of the load; the step to " +
                           percent(next) + " failed: " + rep.newton.reason;
        if (!budget.exhausted().empty())
            return {false, stop, lam};
        if (predicted) { // the same step again from the last state before halving it
            predict = false;
            continue;
        }
        if (++halvings > o.max_step_halvings || dlam / 2 < min_step * 0.999)
            return {false,
                    stop + " (after halving the step " + std::to_string(halvings - 1) + " times)",
                    lam};
        if (++total_halvings > o.max_total_halvings)
            return {false,
                    stop + " (" + std::to_string(o.max_total_halvings) +
                        " step halvings over the run: the load path keeps failing)",
                    lam};
        dlam /= 2;
    }
    return {true, "", 1.0};
}

// Stability out of plane of a planar equilibrium: the 3D Hessian must be positive definite up
// to neutral modes (the same test Newton converges by). Leaves the planar free set in place.
// `solver3d` keeps the 3D pattern's symbolic analysis for the checks and the 3D continuation.
// At a planar state the 3D Hessian is block diagonal: the energy is even in the out-of-plane
// DoFs (z, twists, joint rotations about in-plane axes), so their second derivatives against
// the in-plane ones vanish. The in-plane block is the planar Newton's, positive definite where
// it converged; so the state is stable in 3D exactly where the out-of-plane block is, which is
// what is factorised (`out_free`: the free DoFs of the 3D model that the planar one holds).
// With `full_free` (the 3D model's free set), the lowest mode as well, over those DoFs (zero
// in the in-plane ones): the 3D Hessian's, which is block diagonal here.
Stability stable_out_of_plane(RodNetwork& net, const std::vector<char>& planar_free,
                              const std::vector<char>& out_free, const NewtonOptions& no,
                              NewtonSolver& solver_out,
                              const std::vector<char>* full_free = nullptr) {
    if (std::find(out_free.begin(), out_free.end(), 1) == out_free.end()) {
        Stability none;
        none.stable = true;
        return none;
    }
    net.set_free(out_free);
    std::vector<double> g, h, d;
    net.derivatives(g, h);
    net.scale(d);
    Stability st =
        solver_out.stability(net, no.linear_solver, h, d, no.neutral_eigenvalue,
                             full_free ? StabilityDetail::Mode : StabilityDetail::Verdict);
    if (full_free && !st.mode.empty()) {
        std::vector<int> at(full_free->size(), -1);
        int k = 0;
        for (std::size_t i = 0; i < at.size(); ++i)
            if ((*full_free)[i])
                at[i] = k++;
        std::vector<double> mode(static_cast<std::size_t>(k), 0.0);
        for (std::size_t j = 0; j < st.mode.size(); ++j)
            mode[static_cast<std::size_t>(at[net.free_dof(j)])] = st.mode[j];
        st.mode = std::move(mode);
    }
    net.set_free(planar_free);
    return st;
}

} // namespace

SimulationResult simulate(const design::StrandGraph& graph, const design::SimulationSpec& spec,
                          const Section& section, const SimulationOptions& options) {
    auto t0 = std::chrono::steady_clock::now();
    SimulationOptions o = options;
    o.model.max_edge_mm = spec.max_edge_mm > 0 ? spec.max_edge_mm : auto_edge_length(graph);
    // Clamps act exactly at the boundaries of held regions, on the strands they hold.
    auto hold = [&](const design::NodeSelector& sel) {
        if (!sel.region)
            return;
        ModelOptions::HoldRegion hr;
        hr.box = *sel.region;
        for (std::size_t i = 0; i < graph.strands.size() && !sel.strands.empty(); ++i) {
            const std::string& id = graph.strands[i].id;
            for (const auto& want : sel.strands)
                if (id == want || id.substr(0, id.find('.')) == want)
                    hr.strands.push_back(static_cast<int>(i));
        }
        if (!sel.strands.empty() && hr.strands.empty())
            return; // an unknown strand: reported by the selector itself
        o.model.hold_regions.push_back(hr);
    };
    for (const auto& f : spec.fix)
        if (f.rotations)
            hold(f.where);
    for (const auto& dsp : spec.displace)
        hold(dsp.where);
    SimulationResult res;
    auto net = build_patch_model(graph, section, o.model);
    Scene sc = make_scene(*net, spec, o.file);
    // Relative to the forces in play (the loads, else a strain of 1e-9); round-off sets the
    // floor inside Newton.
    double ea = section.ea();
    o.newton.force_tolerance_n =
        o.tolerance_scale * std::min(1e-9 * ea, sc.load_scale > 0 ? 1e-7 * sc.load_scale : 1e9);
    WorkBudget budget;
    budget.max_iterations = o.max_total_iterations > 0 ? o.max_total_iterations
                                                       : 10L * std::max(1, spec.steps) *
                                                             std::max(1, o.newton.max_iterations);
    budget.max_seconds = o.time_budget_s;
    int total_halvings = 0;

    bool planar = spec.model == design::SimModel::Planar ||
                  (spec.model == design::SimModel::Auto && sc.in_plane);
    if (spec.model == design::SimModel::Planar && !sc.in_plane)
        throw InputError(o.file, spec.json_path + "/model",
                         "\"planar\" cannot carry the out-of-plane loads or displacements given "
                         "(use \"auto\" or \"3d\")");
    res.model_reason = spec.model == design::SimModel::Planar ? "requested"
                       : spec.model == design::SimModel::Full3D
                           ? "requested"
                           : (sc.in_plane ? "loads in plane" : "loads leave the plane");
    NewtonSolver solver;
    const std::vector<char> planar_free = free_mask(*net, sc, true);
    const std::vector<char> full_free = free_mask(*net, sc, false);
    std::vector<char> out_free = full_free;
    for (std::size_t i = 0; i < out_free.size(); ++i)
        out_free[i] = full_free[i] && !planar_free[i];
    net->set_free(planar ? planar_free : full_free);
    std::vector<Checkpoint> checkpoints, continued;
    const bool auto_planar = planar && spec.model == design::SimModel::Auto;
    // The planar path's stability out of plane is checked after steps 1, 2, 4, 8, ... and at
    // the end, so a patch that buckles early is not carried in plane to the full load: the run
    // stops at the first unstable check, and the last stable step is bisected for between it
    // and the last stable check. `stable_upto`: checkpoints[0 .. stable_upto] known stable.
    NewtonSolver solver3d, solver_out;
    const RodNetwork::Snapshot rest = net->snapshot();
    int stable_upto = -1, next_check = 1;
    bool unstable = false;
    auto check_planar = [&] {
        if (static_cast<int>(checkpoints.size()) < next_check)
            return true;
        next_check *= 2;
        if (stable_out_of_plane(*net, planar_free, out_free, o.newton, solver_out).stable) {
            stable_upto = static_cast<int>(checkpoints.size()) - 1;
            return true;
        }
        unstable = true;
        return false;
    };
    RunOutcome out = run_steps(*net, sc, spec.steps, 0.0, o, solver, res.steps,
                               auto_planar || o.keep_step_states ? &checkpoints : nullptr, budget,
                               total_halvings, nullptr,
                               auto_planar ? std::function<bool()>(check_planar) : nullptr);
    double continued_from = 2; // the load the 3D continuation started from (none: > 1)
    if (auto_planar && out.ok) {
        // The last step, unless it was checked on the way.
        if (!unstable && stable_upto != static_cast<int>(checkpoints.size()) - 1)
            unstable =
                !stable_out_of_plane(*net, planar_free, out_free, o.newton, solver_out).stable;
        if (!unstable) {
            res.model_reason += "; the planar equilibrium is stable out of plane";
        } else {
            // The last stable planar step (bisection over the unchecked steps), then 3D from
            // there, the first step starting from the first unstable planar state (a stationary
            // point in 3D: Newton leaves it along its buckling mode).
            int lo = stable_upto, hi = static_cast<int>(checkpoints.size()) - 1; // hi unstable
            while (hi - lo > 1) {
                int mid = (lo + hi) / 2;
                net->restore(checkpoints[mid].state);
                (stable_out_of_plane(*net, planar_free, out_free, o.newton, solver_out).stable
                     ? lo
                     : hi) = mid;
            }
            // The first unstable state's lowest mode, on its out-of-plane block: the 3D
            // continuation's first step starts there and leaves it along that mode, without
            // searching the 3D Hessian's shift (~10 factorisations of the 3D model). Only where
            // that step goes to that state's load (no halving on the planar path between).
            const double hi_load = checkpoints[static_cast<std::size_t>(hi)].load;
            const double lo_load = lo >= 0 ? checkpoints[static_cast<std::size_t>(lo)].load : 0.0;
            Stability saddle;
            if (o.saddle_mode_from_block &&
                std::abs(std::min(1.0, lo_load + 1.0 / spec.steps) - hi_load) < 1e-12) {
                net->restore(checkpoints[static_cast<std::size_t>(hi)].state);
                saddle = stable_out_of_plane(*net, planar_free, out_free, o.newton, solver_out,
                                             &full_free);
            }
            double from = 0;
            if (lo >= 0) {
                net->restore(checkpoints[lo].state);
                from = checkpoints[lo].load;
            } else {
                net->restore(rest);
            }
            res.model_reason += "; the planar equilibrium becomes unstable out of plane after " +
                                format_fixed(100 * from, 1) +
                                " % of the load (indefinite 3D Hessian), so the 3D model was "
                                "solved from there, leaving the plane along the buckling mode";
            planar = false;
            net->set_free(full_free);
            continued_from = from;
            out = run_steps(*net, sc, spec.steps, from, o, solver3d, res.steps,
                            o.keep_step_states ? &continued : nullptr, budget, total_halvings,
                            &checkpoints[static_cast<std::size_t>(hi)].state, {},
                            saddle.mode.empty() ? nullptr : &saddle);
        }
    }
    if (o.keep_step_states) {
        for (const auto& c : checkpoints)
            if (c.load <= continued_from + 1e-12)
                res.step_states.push_back(
                    {c.load, c.state.q, c.state.ref_t, c.state.ref_d1, c.state.joints});
        for (const auto& c : continued)
            res.step_states.push_back(
                {c.load, c.state.q, c.state.ref_t, c.state.ref_d1, c.state.joints});
    }
    res.model = planar ? "planar" : "3d";
    res.max_edge_mm = o.model.max_edge_mm;
    res.max_edge_auto = !(spec.max_edge_mm > 0);
    res.converged = out.ok;
    res.reason = out.ok ? "converged" : out.reason;
    res.load_reached = out.load;
    res.iterations = budget.used;
    if (!res.steps.empty()) {
        res.tolerance_n = res.steps.back().newton.tolerance;
        res.stability = res.steps.back().newton.stability;
    }
    res.ordering = continued_from <= 1 ? solver3d.ordering() : solver.ordering();
    res.dofs = net->dof_count();
    res.free_dofs = net->size();
    res.nodes = net->nodes().size();
    res.edges = net->edge_count();
    res.joints = net->joints().size();
    res.slides = net->slides().size();
    res.energy = net->energy_by_term(net->state());
    for (std::size_t s = 0; s < net->slides().size(); ++s) {
        const Slide& sl = net->slides()[s];
        res.sliding.push_back({graph.crossings[sl.crossing].id,
                               graph.strands[graph.crossings[sl.crossing].sliding_strand()].id,
                               net->state()[net->dof_slide(static_cast<int>(s))]});
    }
    // Reactions: internal force at held DoFs, summed per boundary condition.
    auto grad = net->gradient_full(net->state(), ~0u & ~(1u << static_cast<int>(Term::External)));
    auto reaction_of = [&](const design::NodeSelector& sel, const std::string& path) {
        Vec3 r;
        for (int node : select_nodes(*net, sel, o.file)) {
            r.x += grad[3 * node] - net->loads()[3 * node];
            r.y += grad[3 * node + 1] - net->loads()[3 * node + 1];
            r.z += grad[3 * node + 2] - net->loads()[3 * node + 2];
        }
        res.reactions.push_back({path, r});
    };
    for (const auto& f : spec.fix)
        reaction_of(f.where, f.where.json_path);
    for (const auto& d : spec.displace)
        reaction_of(d.where, d.where.json_path);
    for (std::size_t i = 0; i < net->nodes().size(); ++i) {
        const auto& q = net->state();
        const Vec3& r = net->nodes()[i].rest;
        res.max_displacement_mm = std::max(res.max_displacement_mm,
                                           std::sqrt((q[3 * i] - r.x) * (q[3 * i] - r.x) +
                                                     (q[3 * i + 1] - r.y) * (q[3 * i + 1] - r.y) +
                                                     (q[3 * i + 2] - r.z) * (q[3 * i + 2] - r.z)));
    }
    res.network = std::move(net);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

} // namespace pdw::sim

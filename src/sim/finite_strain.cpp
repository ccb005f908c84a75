// Finite-strain homogenisation: each direction loaded monotonically from the rest state (the
// paper's protocol), the planar equilibrium tested against out-of-plane modes of the cell and of
// supercells, and 3D from the last stable load step where it is unstable.
#include "core/text.hpp"
#include "sim/bloch.hpp"
#include "sim/continuation.hpp"
#include "sim/homogenize_detail.hpp"
#include "sim/linear_solver.hpp"
#include "sim/supercell.hpp"
#include "sim/symmetry.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

namespace pdw::sim::detail {

namespace {

struct Checkpoint {
    double strain = 0;
    RodNetwork::Snapshot state;
};

struct Path {
    bool ok = false;
    std::string reason;
    int steps = 0, iterations = 0;
};

// det(I + H) of the macro deformation (the cell is inverted when it is not positive).
double det_f(const RodNetwork& net) {
    const double* h = &net.state()[net.dof_macro()];
    return (1 + h[0]) * (1 + h[1]) - h[2] * h[2];
}

std::string percent(double e) {
    return format_number(100 * e, 2) + " %";
}

// From the current state at macro strain `from` to `to` along theta: steps of at most
// max_step (or `fixed_steps` equal steps), each predicted by the secant through the last two
// converged states (continuation.hpp; the first step by the affine map of the strain change),
// retried once without the prediction and then halved on failure (max_halvings times in a row
// at most), growing back after a success. An inverted cell is a failure, never a sample. No
// tangent predictor at rest: along a sliding mechanism it follows the linear mode onto another
// branch (squares Type 3 at 30 and 60 deg: E = 0.148 instead of the 0.196 that 5, 10, 50 and
// 100 steps reach without it).
Path load_path(RodNetwork& net, NewtonSolver& solver, const NewtonOptions& no, double theta,
               double from, double to, double max_step, int fixed_steps, int max_halvings,
               bool predictors, std::vector<Checkpoint>* checkpoints,
               const RodNetwork::Snapshot* first_guess = nullptr) {
    Path p;
    const double span = to - from;
    const int n = fixed_steps > 0
                      ? fixed_steps
                      : std::max(1, static_cast<int>(std::ceil(std::abs(span) / max_step - 1e-9)));
    const double full = span / n;
    double step = full, e = from;
    int in_row = 0;
    const int m0 = net.dof_macro();
    RodNetwork::Snapshot prev; // the converged state at e_prev, for the secant
    double e_prev = from;
    bool have_prev = false, predict = predictors;
    // Where an attempt at the current step converged inside out, the smaller steps after it
    // may fail in Newton instead: the collapse is still what stopped the path.
    std::string inverted;
    for (;;) {
        const double remaining = to - e;
        if (std::abs(remaining) <= 1e-12 * std::max(1.0, std::abs(to)))
            break;
        const double next = std::abs(remaining) <= std::abs(step) * (1 + 1e-9) ? to : e + step;
        auto snap = net.snapshot();
        bool predicted = false;
        if (first_guess) { // moved affinely from its own strain to `next`
            net.restore(*first_guess);
            first_guess = nullptr;
            double h[3] = {next, net.state()[m0 + 1], net.state()[m0 + 2]};
            set_macro(net, theta, theta, h);
            predicted = true;
        } else if (predict && have_prev && (e - e_prev) * (next - e) > 0) {
            // The secant moves the nodes with the macro strain's change already.
            predict_secant(net, prev, (next - e) / (e - e_prev));
            net.state()[m0] = next;
            predicted = true;
        } else { // the macro strain to `next`, the nodes moved affinely with it
            double h[3] = {next, net.state()[m0 + 1], net.state()[m0 + 2]};
            set_macro(net, theta, theta, h);
        }
        NewtonReport r = solver.solve(net, no);
        ++p.steps;
        p.iterations += r.iterations;
        const double det = det_f(net);
        if (r.converged && det > 0) {
            prev = std::move(snap);
            e_prev = e;
            have_prev = true;
            predict = predictors;
            e = next;
            in_row = 0;
            inverted.clear();
            step = std::abs(2 * step) < std::abs(full) ? 2 * step : full;
            if (checkpoints)
                checkpoints->push_back({e, net.snapshot()});
            continue;
        }
        net.restore(snap);
        if (r.converged)
            inverted = "the cell turns inside out (det F = " + format_sci(det, 3) + ")";
        const std::string why = !inverted.empty() ? inverted : r.reason;
        const bool spent = no.budget && !no.budget->exhausted().empty();
        if (predicted && !spent) { // the same step again from the last state before halving it
            predict = false;
            continue;
        }
        if (spent || ++in_row > max_halvings) {
            p.reason = "loaded from rest to " + percent(e) + " strain; the step to " +
                       percent(next) + " failed: " + why;
            return p;
        }
        step /= 2;
    }
    p.ok = true;
    return p;
}

// The unit cell and, built when first needed, its supercells, each with its own solver.
class Models {
  public:
    Models(const design::Design& d, const UnitCell& cell, const Section& section,
           const ModelOptions& mo, PeriodicModel& unit, int unit_tiles)
        : m_design(d), m_cell(cell), m_section(section), m_mo(mo), m_unit_tiles(unit_tiles) {
        m_entries[1] = make_entry(unit.network.get(), nullptr);
    }
    RodNetwork& net(int tiles) { return *entry(tiles).net; }
    NewtonSolver& solver(int tiles) { return *entry(tiles).solver; }
    /// Back to rest, loaded along theta, with the planar or the 3D free set.
    void reset(int tiles, double theta, bool planar) {
        Entry& e = entry(tiles);
        e.net->restore(e.rest);
        e.net->set_macro_direction(theta);
        e.net->set_free(planar ? e.planar : e.full);
    }
    void set_planar(int tiles, bool planar) {
        Entry& e = entry(tiles);
        e.net->set_free(planar ? e.planar : e.full);
    }
    /// Stability out of plane of the unit cell's current planar state, repeated over a
    /// supercell of `tiles` x `tiles` cells (1: the cell itself). Leaves the unit planar.
    /// The whole 3D Hessian: its out-of-plane block alone misses couplings (measured: the
    /// Fig. 4 one-fused cell at 15 deg and 10 % buckles, and that block is definite there).
    Stability out_of_plane(int tiles, double theta, double neutral) {
        Entry& e = entry(tiles);
        if (tiles == 1) {
            set_planar(1, false);
        } else {
            map_from_unit(tiles, theta);
            e.net->set_free(e.full);
        }
        // The symbolic analysis of the 3D pattern is kept across directions.
        if (!e.chol) {
            e.chol = std::make_unique<SparseSolver>();
            e.chol->analyze(e.net->pattern());
        }
        std::vector<double> g, h, d;
        e.net->derivatives(g, h);
        e.net->scale(d);
        Stability st =
            assess_stability(*e.chol, e.net->pattern(), h, d, neutral, StabilityDetail::Verdict);
        if (tiles == 1)
            set_planar(1, true);
        return st;
    }
    /// 0 where the unit cell's current planar state is stable out of plane on the `largest`
    /// supercell, else the smallest supercell (cells per side) found with an unstable mode.
    /// Bloch waves of the smallest base supercell (1 x 1 where the cell's stencils allow it)
    /// stand for the largest one; the base's own modes (k = 0, with its macro strain) are its
    /// check. Leaves the unit planar.
    int unstable_cells(int largest, double theta, double neutral, bool bloch) {
        const int base = bloch ? bloch_base(largest) : largest;
        if (base == largest) { // the supercell itself: its modes include every divisor's
            if (out_of_plane(largest, theta, neutral).stable)
                return 0;
            if (largest > 1 && !out_of_plane(1, theta, neutral).stable)
                return 1;
            if (largest > 2 && largest % 2 == 0 && !out_of_plane(2, theta, neutral).stable)
                return 2;
            return largest;
        }
        if (!out_of_plane(base, theta, neutral).stable)
            return base > 1 && !out_of_plane(1, theta, neutral).stable ? 1 : base;
        Entry& e = entry(base);
        BlochVerdict v = e.bloch->scan(*e.net, largest / base, neutral);
        return v.stable ? 0 : v.cells * base;
    }
    /// The base of the Bloch scan for the largest supercell: the smallest divisor whose model
    /// supports it (largest: none, the supercell is checked whole).
    int bloch_base(int largest) {
        for (int b = 1; b < largest; ++b) {
            if (largest % b != 0)
                continue;
            Entry& e = entry(b);
            if (!e.bloch)
                e.bloch = std::make_unique<BlochStability>(*e.net);
            if (e.bloch->supported())
                return m_base = b;
        }
        return m_base = largest;
    }
    /// Whether the largest supercell's modes were checked as Bloch waves.
    bool by_waves(int largest) const { return m_base > 0 && m_base < largest; }
    /// Copies the unit cell's current state onto the supercell (tiles > 1), its reference
    /// frames transported from the supercell's rest state (not from whatever state it held
    /// last: the result does not depend on the directions solved before).
    void map_from_unit(int tiles, double theta) {
        Entry& e = entry(tiles);
        e.net->restore(e.rest);
        map_to_supercell(net(1), *e.net, m_unit_tiles * m_cell.a1, m_unit_tiles * m_cell.a2, theta);
    }

  private:
    struct Entry {
        RodNetwork* net = nullptr;
        std::unique_ptr<PeriodicModel> owned;
        RodNetwork::Snapshot rest;
        std::vector<char> planar, full;
        std::unique_ptr<NewtonSolver> solver;
        std::unique_ptr<SparseSolver> chol; ///< analysed for the 3D free set
        std::unique_ptr<BlochStability> bloch;
    };
    Entry& entry(int tiles) {
        auto it = m_entries.find(tiles);
        if (it != m_entries.end())
            return it->second;
        std::unique_ptr<PeriodicModel> owned;
        { // one build at a time across the sweep's threads (the patch's strand graph: CGAL)
            static std::mutex building;
            std::lock_guard<std::mutex> lock(building);
            owned = std::make_unique<PeriodicModel>(
                build_periodic_model(m_design, m_cell, m_section, m_mo, tiles * m_unit_tiles));
        }
        RodNetwork* net = owned->network.get();
        return m_entries[tiles] = make_entry(net, std::move(owned));
    }
    /// A model at rest with its planar and 3D free sets and a solver of its own.
    static Entry make_entry(RodNetwork* net, std::unique_ptr<PeriodicModel> owned) {
        Entry e;
        e.net = net;
        e.owned = std::move(owned);
        e.rest = net->snapshot();
        e.planar = cell_free_mask(*net, true, false);
        e.full = cell_free_mask(*net, false, false);
        e.solver = std::make_unique<NewtonSolver>();
        return e;
    }
    const design::Design& m_design;
    const UnitCell& m_cell;
    const Section& m_section;
    ModelOptions m_mo;
    int m_unit_tiles;
    std::map<int, Entry> m_entries;
    int m_base = 0; ///< bloch_base's answer (0: not asked)
};

void take_values(const RodNetwork& net, double strain, DirectionSample& s) {
    s.e_n_per_mm = net.partial_derivative(net.dof_macro()) / (strain * net.cell().area());
    s.nu = -net.state()[net.dof_macro() + 1] / strain;
    s.shear = net.state()[net.dof_macro() + 2] / strain;
    s.limits_engaged =
        net.energy_by_term(net.state())[static_cast<int>(Term::SlideLimit)] > 0 || s.limits_engaged;
}

/// A direction's planar equilibrium at the full strain: what a continuation starts from and what
/// it is compared with.
struct Planar {
    bool ok = false;
    double e = 0, nu = 0, shear = 0;
    bool limits = false;
    int iterations = 0;
    RodNetwork::Snapshot state;
    double rate = 0; ///< in a chain: the largest DoF change from its predecessor per radian
};

Planar planar_state(const RodNetwork& net, double strain, int iterations) {
    DirectionSample s;
    take_values(net, strain, s);
    return {true, s.e_n_per_mm, s.nu, s.shear, s.limits_engaged, iterations, net.snapshot()};
}

/// The same branch: E to `tol` of itself plus `e_noise` (what Newton's residual tolerance leaves
/// undetermined in E), nu and the shear to `tol` (of themselves where larger than 1), the same
/// sliding limits engaged.
bool same_branch(const Planar& x, const Planar& y, double e_noise, double tol) {
    auto close = [&](double a, double b, double scale, double noise) {
        return std::abs(a - b) <= tol * std::max({scale, std::abs(a), std::abs(b)}) + noise;
    };
    return x.ok && y.ok && close(x.e, y.e, 0, e_noise) && close(x.nu, y.nu, 1, 0) &&
           close(x.shear, y.shear, 1, 0) && x.limits == y.limits;
}

/// The anchors of a run of consecutive directions [first, last]: its ends, and as few between
/// as keep every arc between two anchors within `spacing` (radians; 0: every direction).
std::vector<int> anchors_of_run(const std::vector<double>& thetas, int first, int last,
                                double spacing) {
    std::vector<int> a{first};
    for (int k = first + 1; k <= last; ++k) {
        auto far = [&](int from) { return std::abs(thetas[k] - thetas[from]) > spacing + 1e-12; };
        if (far(a.back()) && k - 1 > a.back())
            a.push_back(k - 1);
        if (far(a.back()) || k == last)
            a.push_back(k);
    }
    return a;
}

} // namespace

void finite_strain(const design::Design& d, const UnitCell& cell, const Section& section,
                   const ModelOptions& mo, PeriodicModel& unit, const std::vector<double>& thetas,
                   const HomogenizationOptions& o, HomogenizationResult& res) {
    Models first(d, cell, section, mo, unit, std::max(1, o.tiles)); ///< the caller's cell's
    const int nd = static_cast<int>(thetas.size());
    // Work is bounded per direction (so one hard direction cannot starve the others) and, by
    // the time budget, over the sweep.
    const auto start = std::chrono::steady_clock::now();
    NewtonOptions base = o.newton;
    base.force_tolerance_n = o.tolerance_scale * 1e-9 * section.ea();
    const double size = std::sqrt(unit.network->cell().area());
    const double neutral = base.neutral_eigenvalue;
    // The cell, then the largest supercell's modes (whose include those of every divisor), as
    // Bloch waves where the cell's stencils allow (Models::unstable_cells).
    // stability_tiles = 0 (the default): a supercell spanning at least 4 lattice units of the
    // pattern per side (4 x 4 cells of a 1 x 1 grid, squares or circles cell, 2 x 2 of a 2 x 2
    // grid cell or of a periodic domain of 2 x 2 cells).
    int tiles = o.stability_tiles;
    if (tiles <= 0) {
        const int span = std::max(cell.columns, cell.rows) * std::max(1, o.tiles);
        tiles = std::max(2, (4 + span - 1) / span);
    }
    const int largest = std::max(1, tiles); ///< the stability supercell (cells per side)
    first.reset(1, 0, true);
    res.free_dofs = first.net(1).size();
    // One direction of each orbit of the cell's symmetries is solved; the others are its images.
    std::vector<DirectionSymmetry> syms;
    if (o.use_symmetry)
        syms = direction_symmetries(first.net(1));
    const DirectionOrbits orbits = direction_orbits(thetas, syms);
    std::vector<int> todo;
    for (int k = 0; k < static_cast<int>(thetas.size()); ++k)
        if (orbits.source[static_cast<std::size_t>(k)] == k)
            todo.push_back(k);
    if (orbits.solved < static_cast<int>(thetas.size()))
        for (const auto& s : syms)
            res.symmetries.push_back(s.describe());
    res.solved_directions = orbits.solved;
    const bool continued = o.model_kind != design::SimModel::Full3D && o.anchor_spacing_deg > 0;
    res.anchor_spacing_deg = continued ? o.anchor_spacing_deg : 0;
    res.branch_tolerance = o.branch_tolerance;
    const int ntodo = static_cast<int>(todo.size());

    // One direction's work: its iterations (per 10 % of strain) and what is left of the sweep's
    // time.
    auto direction_budget = [&] {
        WorkBudget budget;
        budget.max_iterations =
            static_cast<long>(static_cast<double>(o.max_iterations_per_direction) *
                              std::max(1.0, std::abs(o.strain) / 0.1));
        if (o.time_budget_s > 0)
            budget.max_seconds =
                std::max(1e-9, o.time_budget_s - std::chrono::duration<double>(
                                                     std::chrono::steady_clock::now() - start)
                                                     .count());
        return budget;
    };

    // One direction from rest on `models` (a thread's own), with its own work budget; its
    // planar equilibrium at the full strain in `planar` where it reached one.
    auto solve_direction = [&](Models& models, int k, long& used, Planar* planar) {
        const double theta = thetas[k];
        DirectionSample smp;
        smp.theta_deg = theta * 180 / PI;
        smp.converged = false;
        WorkBudget budget = direction_budget();
        NewtonOptions no = base;
        no.budget = &budget;
        auto fail = [&](const std::string& why) { smp.reason = why; };
        for (double f : o.fail_from_rest_deg)
            if (std::abs(f - smp.theta_deg) < 1e-9) {
                fail("refused (fault injection)");
                used = 0;
                return smp;
            }
        if (o.model_kind == design::SimModel::Full3D) {
            models.reset(largest, theta, false);
            models.net(largest).perturb(1e-6 * size, 1);
            Path p = load_path(models.net(largest), models.solver(largest), no, theta, 0, o.strain,
                               o.max_strain_step, o.strain_steps, o.max_step_halvings,
                               o.path_predictors, nullptr);
            smp.load_steps = p.steps;
            smp.iterations = p.iterations;
            smp.model = "3d";
            smp.mode_cells = largest;
            if (p.ok) {
                take_values(models.net(largest), o.strain, smp);
                smp.converged = true;
            } else {
                fail(p.reason);
            }
        } else {
            const bool check = o.model_kind == design::SimModel::Auto;
            std::vector<Checkpoint> cps;
            models.reset(1, theta, true);
            Path p = load_path(models.net(1), models.solver(1), no, theta, 0, o.strain,
                               o.max_strain_step, o.strain_steps, o.max_step_halvings,
                               o.path_predictors, check ? &cps : nullptr);
            smp.load_steps = p.steps;
            smp.iterations = p.iterations;
            if (!p.ok) {
                fail(p.reason);
            } else {
                take_values(models.net(1), o.strain, smp);
                smp.converged = true;
                if (planar)
                    *planar = planar_state(models.net(1), o.strain, p.iterations);
                // The cell's modes, then the largest supercell's (as Bloch waves of the cell
                // where its stencils allow it): where one is unstable, the smallest supercell
                // found to buckle is the one continued in 3D.
                const int bad =
                    check ? models.unstable_cells(largest, theta, neutral, o.bloch_waves) : 0;
                if (bad) {
                    // The last stable planar load step (bisection), then 3D from there on the
                    // smallest supercell that buckles, with the symmetry broken out of plane.
                    int lo = -1, hi = static_cast<int>(cps.size()) - 1;
                    while (hi - lo > 1) {
                        int mid = (lo + hi) / 2;
                        models.net(1).restore(cps[mid].state);
                        (models.out_of_plane(bad, theta, neutral).stable ? lo : hi) = mid;
                    }
                    // The 3D path's first step starts from the first unstable planar state
                    // (a stationary point in 3D, which Newton leaves along its buckling mode).
                    models.net(1).restore(cps[hi].state);
                    RodNetwork::Snapshot guess = models.net(1).snapshot();
                    if (bad > 1) {
                        models.map_from_unit(bad, theta);
                        guess = models.net(bad).snapshot();
                    }
                    double from = 0;
                    if (lo >= 0) {
                        models.net(1).restore(cps[lo].state);
                        from = cps[lo].strain;
                    } else {
                        models.reset(1, theta, true);
                    }
                    smp.e_planar = smp.e_n_per_mm;
                    smp.nu_planar = smp.nu;
                    if (bad == 1)
                        models.set_planar(1, false);
                    else
                        models.map_from_unit(bad, theta);
                    RodNetwork& m = models.net(bad);
                    if (bad > 1)
                        models.set_planar(bad, false);
                    m.perturb(1e-6 * size, 1);
                    Path p3 =
                        load_path(m, models.solver(bad), no, theta, from, o.strain,
                                  o.max_strain_step, 0, o.max_step_halvings, o.path_predictors,
                                  nullptr, o.path_predictors ? &guess : nullptr);
                    smp.load_steps += p3.steps;
                    smp.iterations += p3.iterations;
                    smp.model = "3d";
                    smp.mode_cells = bad;
                    smp.buckled_at_strain = from;
                    if (p3.ok) {
                        take_values(m, o.strain, smp);
                    } else {
                        smp.converged = false;
                        fail("unstable out of plane (" + std::to_string(bad) + " x " +
                             std::to_string(bad) + " cells) and the 3D model " + p3.reason);
                    }
                    models.set_planar(1, true);
                }
            }
        }
        used = budget.used;
        return smp;
    };

    // Directions loaded from rest are independent (the supercells mapped from their rest
    // frames), and so are the arcs between them: threads take them in turn, each with its own
    // models, and the samples come out the same whatever thread solved them.
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int nthreads = std::clamp(o.threads > 0 ? o.threads : hw, 1, std::max(1, ntodo));
    struct Slot {
        DirectionSample smp;
        long used = 0;
        bool from_rest = false;
        Planar rest; ///< loaded from rest: its planar equilibrium at the full strain
    };
    std::vector<Slot> slots(static_cast<std::size_t>(nd));
    std::atomic<long> discarded{0}; ///< continuation iterations not kept (a branch that left)
    auto slot = [&](int k) -> Slot& { return slots[static_cast<std::size_t>(k)]; };
    auto from_rest = [&](Models& m, int k) {
        Slot& sl = slot(k);
        sl.smp = solve_direction(m, k, sl.used, &sl.rest);
        sl.from_rest = true;
    };
    // Directions between anchors that are to be loaded from rest (they buckle, or the chains
    // disagree there): solved after the arcs, each a task of its own, so that an arc with
    // many of them does not keep the other threads waiting.
    std::vector<int> deferred;
    std::vector<char> pending(static_cast<std::size_t>(nd), 0);
    std::mutex deferred_mutex;
    auto later = [&](int k) {
        pending[static_cast<std::size_t>(k)] = 1;
        std::lock_guard<std::mutex> lock(deferred_mutex);
        deferred.push_back(k);
    };

    // Continuation: the planar equilibrium at the full strain followed from direction `from`
    // (loaded from rest) to each next direction up to `to` in turn, one Newton solve each from
    // the secant through the last two directions' states with the macro strain turned to the
    // new one (the first: the nodes moved affinely with the strain); stops at the first that
    // fails.
    auto chain = [&](Models& m, int from, int to) {
        std::vector<Planar> out(static_cast<std::size_t>(std::abs(to - from) + 1));
        const Planar *seed = &slot(from).rest, *prev = nullptr;
        const int dir = to > from ? 1 : -1;
        for (int k = from + dir; seed->ok && k != to + dir; k += dir) {
            const double theta = thetas[static_cast<std::size_t>(k)];
            WorkBudget budget = direction_budget();
            NewtonOptions no = base;
            no.budget = &budget;
            RodNetwork& net = m.net(1);
            m.reset(1, theta, true);
            net.restore(seed->state);
            const double before = thetas[static_cast<std::size_t>(k - dir)];
            if (prev) { // the secant through the last two directions
                predict_secant(net, prev->state,
                               (theta - before) /
                                   (before - thetas[static_cast<std::size_t>(k - 2 * dir)]));
                net.set_macro_direction(theta);
            } else {
                const int m0 = net.dof_macro();
                const double h[3] = {o.strain, net.state()[m0 + 1], net.state()[m0 + 2]};
                set_macro(net, before, theta, h);
            }
            NewtonReport r = m.solver(1).solve(net, no);
            Planar& p = out[static_cast<std::size_t>(std::abs(k - from))];
            if (r.converged && det_f(net) > 0) {
                p = planar_state(net, o.strain, r.iterations);
                double change = 0;
                for (std::size_t i = 0; i < p.state.q.size(); ++i)
                    change = std::max(change, std::abs(p.state.q[i] - seed->state.q[i]));
                p.rate = change / std::max(1e-12, std::abs(theta - before));
            } else {
                p.iterations = r.iterations;
            }
            prev = seed;
            seed = &p;
        }
        return out;
    };
    const double tol = o.branch_tolerance;
    // E's part left undetermined by Newton's residual tolerance: a residual force over the cell's
    // size in its strain energy's derivative along the load.
    const double e_noise = base.force_tolerance_n / (std::abs(o.strain) * size);
    // Direction k continued at the full strain from direction `from`: the planar state p.
    auto set_continued = [&](Slot& sl, const Planar& p, int k, int from, long iterations) {
        DirectionSample& smp = sl.smp;
        smp = {};
        smp.theta_deg = thetas[static_cast<std::size_t>(k)] * 180 / PI;
        smp.e_n_per_mm = p.e;
        smp.nu = p.nu;
        smp.shear = p.shear;
        smp.limits_engaged = p.limits;
        smp.iterations = static_cast<int>(iterations);
        smp.load_steps = 1;
        smp.continued_from_deg = thetas[static_cast<std::size_t>(from)] * 180 / PI;
        sl.used = iterations;
        sl.from_rest = false;
        sl.rest = p;
    };
    // Whether the planar state p of direction k is unstable out of plane (the cell's modes and
    // the largest supercell's, as for a direction loaded from rest).
    auto unstable = [&](Models& m, const Planar& p, int k) {
        const double theta = thetas[static_cast<std::size_t>(k)];
        m.reset(1, theta, true);
        m.net(1).restore(p.state);
        return m.unstable_cells(largest, theta, neutral, o.bloch_waves) != 0;
    };
    // Direction k from the forward chain's state (from a), kept between anchors a and b.
    auto accept = [&](Models& m, const Planar& p, int k, int a, int b, long iterations) {
        Slot& sl = slot(k);
        set_continued(sl, p, k, k - 1, iterations);
        sl.smp.anchors_deg = {thetas[static_cast<std::size_t>(a)] * 180 / PI,
                              thetas[static_cast<std::size_t>(b)] * 180 / PI};
        // Out of plane as a direction loaded from rest; where unstable, loaded from rest (its
        // 3D path starts from the last stable planar load step).
        if (o.model_kind == design::SimModel::Auto && unstable(m, p, k)) {
            discarded += iterations;
            later(k);
        }
    };
    // Every direction strictly between a and b (both loaded from rest), continued from a
    // forwards: a smooth chain that reaches b's own equilibrium is kept. Else also from b
    // backwards: where each chain reaches the other end's own equilibrium, a direction is kept
    // where the two chains agree (a fold passed by one chain, which lags on the branch it came
    // from, shows as their disagreement) and loaded from rest where they do not. Else split at
    // the middle (loaded from rest) and each half done so.
    // A chain without a jump: no step's state change per radian more than 3x its neighbour's
    // (a chain that falls off a fold onto another branch jumps: the Fig. 4 cell with a
    // diagonal pair fused moves 3.5 mm in one 0.9 deg step there, against 0.02 mm in the
    // steps around; the smooth chains of the example cells vary by at most 2.7x, most by less
    // than 1.3x; the others by 6.3x and more).
    auto smooth = [&](const std::vector<Planar>& c) {
        const double floor = 1e-9 * size;
        for (std::size_t i = 2; i < c.size(); ++i) {
            const double x = std::max(c[i - 1].rate, floor), y = std::max(c[i].rate, floor);
            if (!c[i].ok || std::max(x, y) > 3 * std::min(x, y))
                return false;
        }
        return true;
    };
    std::function<void(Models&, int, int)> arc = [&](Models& m, int a, int b) {
        if (b - a < 2)
            return;
        if (slot(a).smp.model == "3d" && slot(b).smp.model == "3d") {
            // Both ends buckle out of plane: so will the directions between, whose 3D paths
            // start from the last stable load step from rest (a chain would only be checked).
            for (int k = a + 1; k < b; ++k)
                later(k);
            return;
        }
        const std::vector<Planar> fwd = chain(m, a, b);
        auto at = [](const std::vector<Planar>& c, int i) -> const Planar& {
            return c[static_cast<std::size_t>(i)];
        };
        long spent = 0;
        for (const auto& p : fwd)
            spent += p.iterations;
        // One smooth branch from a's equilibrium to b's: the chain back from b would follow it.
        if (smooth(fwd) && same_branch(fwd.back(), slot(b).rest, e_noise, tol)) {
            for (int k = a + 1; k < b; ++k) {
                spent -= at(fwd, k - a).iterations;
                accept(m, at(fwd, k - a), k, a, b, at(fwd, k - a).iterations);
            }
            discarded += spent;
            return;
        }
        const std::vector<Planar> bwd = chain(m, b, a);
        for (const auto& p : bwd)
            spent += p.iterations;
        if (same_branch(fwd.back(), slot(b).rest, e_noise, tol) &&
            same_branch(bwd.back(), slot(a).rest, e_noise, tol)) {
            for (int k = a + 1; k < b; ++k) {
                const Planar &f = at(fwd, k - a), &g = at(bwd, b - k);
                const long its = f.iterations + g.iterations;
                spent -= its;
                if (same_branch(f, g, e_noise, tol)) {
                    accept(m, f, k, a, b, its);
                } else {
                    discarded += its;
                    later(k);
                }
            }
            discarded += spent;
            return;
        }
        discarded += spent;
        const int mid = (a + b) / 2;
        from_rest(m, mid);
        if (slot(mid).rest.ok) {
            arc(m, a, mid);
            arc(m, mid, b);
        } else { // no planar equilibrium to continue from or to check against
            for (int k = a + 1; k < b; ++k)
                if (k != mid)
                    later(k);
        }
    };

    // Anchors: every direction where continuation is off; else the ends of each run of
    // consecutive directions to solve and enough between them that no arc spans more than
    // anchor_spacing_deg.
    std::vector<int> anchors;
    std::vector<std::pair<int, int>> arcs;
    for (int i = 0; i < ntodo;) {
        int j = i;
        while (j + 1 < ntodo &&
               todo[static_cast<std::size_t>(j + 1)] == todo[static_cast<std::size_t>(j)] + 1)
            ++j;
        const int lo = todo[static_cast<std::size_t>(i)], hi = todo[static_cast<std::size_t>(j)];
        if (!continued) {
            for (int k = lo; k <= hi; ++k)
                anchors.push_back(k);
        } else {
            const std::vector<int> run =
                anchors_of_run(thetas, lo, hi, o.anchor_spacing_deg * PI / 180);
            for (std::size_t r = 0; r < run.size(); ++r) {
                anchors.push_back(run[r]);
                if (r > 0 && run[r] - run[r - 1] > 1)
                    arcs.emplace_back(run[r - 1], run[r]);
            }
        }
        i = j + 1;
    }

    std::mutex mutex;
    std::exception_ptr error;
    bool by_waves = false;
    std::atomic<int> done{0};
    auto progress = [&](int add) {
        const int now = done += add;
        if (o.progress) {
            std::lock_guard<std::mutex> lock(mutex);
            o.progress(std::min(now, ntodo), ntodo);
        }
    };
    std::vector<PeriodicModel> units;
    std::vector<std::unique_ptr<Models>> own;
    if (nthreads > 1) { // each thread's own cell (built as the caller's), assembly on one thread
        ModelOptions mo1 = mo;
        mo1.threads = 1;
        unit.network->set_assembly_threads(1);
        for (int t = 1; t < nthreads; ++t) {
            units.push_back(build_periodic_model(d, cell, section, mo1, o.tiles));
            own.push_back(std::make_unique<Models>(d, cell, section, mo1, units.back(),
                                                   std::max(1, o.tiles)));
        }
    }
    // Tasks 0..n-1 across the threads, each thread on its own models.
    auto in_parallel = [&](int n, const std::function<void(Models&, int)>& task) {
        std::atomic<int> next{0};
        auto work = [&](Models& m) {
            try {
                for (int i; (i = next++) < n;) {
                    {
                        std::lock_guard<std::mutex> lock(mutex);
                        if (error)
                            return;
                    }
                    task(m, i);
                }
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex);
                if (!error)
                    error = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(mutex);
            by_waves = by_waves || m.by_waves(largest);
        };
        std::vector<std::thread> pool;
        for (int t = 1; t < std::min(nthreads, n); ++t)
            pool.emplace_back(work, std::ref(*own[static_cast<std::size_t>(t - 1)]));
        work(first);
        for (auto& th : pool)
            th.join();
    };
    // A solved direction (not an image) and one whose solution failed.
    auto own_dir = [&](int k) {
        return k >= 0 && k < nd && orbits.source[static_cast<std::size_t>(k)] == k;
    };
    auto failed = [&](int k) { return own_dir(k) && !slot(k).smp.converged; };
    in_parallel(static_cast<int>(anchors.size()), [&](Models& m, int i) {
        from_rest(m, anchors[static_cast<std::size_t>(i)]);
        progress(1);
    });
    if (!error)
        in_parallel(static_cast<int>(arcs.size()), [&](Models& m, int i) {
            const auto [a, b] = arcs[static_cast<std::size_t>(i)];
            if (slot(a).rest.ok && slot(b).rest.ok) {
                arc(m, a, b);
            } else { // no planar equilibrium to continue from or to check against
                for (int k = a + 1; k < b; ++k)
                    later(k);
            }
            // The arc's planar states are kept only beside a failed or a deferred direction
            // (to continue it from, below): the anchors' status is known, and the arc's own.
            int left = 0;
            auto keep_beside = [&](int k) {
                return failed(k) || (k >= 0 && k < nd && pending[static_cast<std::size_t>(k)]);
            };
            for (int k = a + 1; k < b; ++k) {
                left += pending[static_cast<std::size_t>(k)];
                if (!keep_beside(k - 1) && !keep_beside(k + 1))
                    slot(k).rest = {};
            }
            progress(b - a - 1 - left);
        });
    // The deferred directions, in order (each on its own models: the samples do not depend on
    // which thread solved them).
    std::sort(deferred.begin(), deferred.end());
    if (!error)
        in_parallel(static_cast<int>(deferred.size()), [&](Models& m, int i) {
            from_rest(m, deferred[static_cast<std::size_t>(i)]);
            progress(1);
        });
    if (nthreads > 1)
        unit.network->set_assembly_threads(mo.threads);
    if (error)
        std::rethrow_exception(error);

    // Directions whose load from rest failed (a mechanism's walk over the work budget, a load
    // step that cannot be halved further): each block of them continued at the full strain
    // from its neighbour in planar equilibrium, forwards from the one before it and then
    // backwards from the one after it; kept where the chain converges (and, in auto, is
    // stable out of plane), named by from_rest_failure.
    if (o.model_kind != design::SimModel::Full3D && o.continue_failed) {
        auto good = [&](int k) {
            return own_dir(k) && slot(k).smp.converged && slot(k).smp.model == "planar" &&
                   slot(k).rest.ok;
        };
        auto rescue = [&](int from, int to) {
            const std::vector<Planar> c = chain(first, from, to);
            for (const Planar& p : c)
                discarded += p.iterations;
            const int dir = to > from ? 1 : -1;
            for (int k = from + dir; k != to + dir; k += dir) {
                const Planar& p = c[static_cast<std::size_t>(std::abs(k - from))];
                if (!p.ok || !failed(k))
                    break;
                if (o.model_kind == design::SimModel::Auto && unstable(first, p, k))
                    break;
                Slot& sl = slot(k);
                const std::string why = sl.smp.reason;
                discarded += sl.used; // the failed load from rest
                set_continued(sl, p, k, k - dir, p.iterations);
                discarded -= p.iterations;
                sl.smp.from_rest_failure = why;
            }
        };
        for (int k = 0; k < nd; ++k) {
            if (!failed(k))
                continue;
            int last = k;
            while (failed(last + 1))
                ++last;
            if (good(k - 1))
                rescue(k - 1, last);
            int lo = k; // the first still failed: the forward chain kept k .. lo - 1
            while (lo <= last && !failed(lo))
                ++lo;
            if (lo <= last && good(last + 1))
                rescue(last + 1, lo);
            k = last;
        }
    }
    std::vector<DirectionSample> samples(static_cast<std::size_t>(nd));
    std::vector<long> used(static_cast<std::size_t>(nd), 0);
    for (int k = 0; k < nd; ++k) {
        res.rest_directions += slot(k).from_rest;
        res.rescued_directions += !slot(k).smp.from_rest_failure.empty();
        samples[static_cast<std::size_t>(k)] = std::move(slot(k).smp);
        used[static_cast<std::size_t>(k)] = slot(k).used;
    }
    // The images: the mapped state has the same E and nu, a mirror negates the macro shear.
    for (int k = 0; k < nd; ++k) {
        const int src = orbits.source[static_cast<std::size_t>(k)];
        if (src == k)
            continue;
        DirectionSample& smp = samples[static_cast<std::size_t>(k)];
        smp = samples[static_cast<std::size_t>(src)];
        smp.theta_deg = thetas[static_cast<std::size_t>(k)] * 180 / PI;
        if (orbits.mirrored[static_cast<std::size_t>(k)])
            smp.shear = -smp.shear;
        smp.iterations = 0;
        smp.load_steps = 0;
        smp.continued_from_deg = -1;
        smp.anchors_deg = {-1, -1};
        smp.image_of_deg = samples[static_cast<std::size_t>(src)].theta_deg;
        if (!smp.converged)
            smp.reason =
                "as its image at " + format_fixed(smp.image_of_deg, 1) + " deg: " + smp.reason;
    }
    int in_3d = 0;
    long total = 0;
    for (int k = 0; k < nd; ++k) {
        const DirectionSample& smp = samples[static_cast<std::size_t>(k)];
        total += used[static_cast<std::size_t>(k)];
        in_3d += smp.model == "3d";
        if (!smp.converged && res.converged) {
            res.converged = false;
            res.reason =
                "no equilibrium at " + format_fixed(smp.theta_deg, 1) + " deg: " + smp.reason;
        }
        res.samples.push_back(smp);
    }
    res.iterations = total + discarded;
    const std::string n3 = std::to_string(in_3d) + " of " + std::to_string(nd);
    if (o.model_kind == design::SimModel::Full3D) {
        res.model = "3d";
        res.model_reason = "requested: the 3D model of " + std::to_string(largest) + " x " +
                           std::to_string(largest) + " cells, from a perturbed rest state";
    } else if (o.model_kind == design::SimModel::Planar) {
        res.model = "planar";
        res.model_reason = "requested (no out-of-plane check)";
    } else {
        res.model = in_3d == 0 ? "planar" : in_3d == nd ? "3d" : "planar and 3d";
        const std::string sc = std::to_string(largest) + " x " + std::to_string(largest);
        res.stability_cells = largest;
        res.stability_check = by_waves ? "bloch-waves" : "supercell";
        res.model_reason =
            (res.continued_directions() > 0
                 ? std::string("loaded in the plane (from rest, or continued between directions "
                               "loaded from rest); ")
                 : std::string("each direction loaded from rest in the plane; ")) +
            "the 3D Hessian of the cell and " +
            (by_waves ? "its Bloch waves of " + sc + " cells" : "of " + sc + " cells") +
            " checked at its planar equilibrium: " +
            (in_3d == 0 ? std::string("stable in every direction")
                        : "unstable in " + n3 +
                              " directions, solved in 3D from the last stable load step");
    }
}

} // namespace pdw::sim::detail

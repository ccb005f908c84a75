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
            step = std::abs(2 * step) < std::abs(full) ? 2 * step : full;
            if (checkpoints)
                checkpoints->push_back({e, net.snapshot()});
            continue;
        }
        net.restore(snap);
        const std::string why =
            r.converged ? "the cell turns inside out (det F = " + format_sci(det, 3) + ")"
                        : r.reason;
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
    const int ntodo = static_cast<int>(todo.size());

    // One direction from rest on `models` (a thread's own), with its own work budget.
    auto solve_direction = [&](Models& models, int k, long& used) {
        const double theta = thetas[k];
        DirectionSample smp;
        smp.theta_deg = theta * 180 / PI;
        smp.converged = false;
        WorkBudget budget;
        NewtonOptions no = base;
        no.budget = &budget;
        budget.max_iterations =
            static_cast<long>(static_cast<double>(o.max_iterations_per_direction) *
                              std::max(1.0, std::abs(o.strain) / 0.1));
        if (o.time_budget_s > 0)
            budget.max_seconds =
                std::max(1e-9, o.time_budget_s - std::chrono::duration<double>(
                                                     std::chrono::steady_clock::now() - start)
                                                     .count());
        auto fail = [&](const std::string& why) { smp.reason = why; };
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

    // Directions are independent (each from rest, the supercells mapped from their rest
    // frames): threads take them in turn, each with its own models, and the samples come out
    // in order whatever thread solved them.
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int nthreads = std::clamp(o.threads > 0 ? o.threads : hw, 1, std::max(1, ntodo));
    std::vector<DirectionSample> samples(static_cast<std::size_t>(nd));
    std::vector<long> used(static_cast<std::size_t>(nd), 0);
    std::atomic<int> next{0};
    std::mutex mutex;
    int done = 0;
    std::exception_ptr error;
    bool by_waves = false;
    auto work = [&](Models& m) {
        try {
            for (int i; (i = next++) < ntodo;) {
                {
                    std::lock_guard<std::mutex> lock(mutex);
                    if (error)
                        return;
                }
                const int k = todo[static_cast<std::size_t>(i)];
                samples[static_cast<std::size_t>(k)] =
                    solve_direction(m, k, used[static_cast<std::size_t>(k)]);
                std::lock_guard<std::mutex> lock(mutex);
                ++done;
                if (o.progress)
                    o.progress(done, ntodo);
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(mutex);
            if (!error)
                error = std::current_exception();
        }
        std::lock_guard<std::mutex> lock(mutex);
        by_waves = by_waves || m.by_waves(largest);
    };
    if (nthreads == 1) {
        work(first);
    } else {
        // Each thread's own cell (built as the caller's), assembly on one thread each.
        ModelOptions mo1 = mo;
        mo1.threads = 1;
        unit.network->set_assembly_threads(1);
        std::vector<PeriodicModel> units;
        std::vector<std::unique_ptr<Models>> own;
        for (int t = 1; t < nthreads; ++t) {
            units.push_back(build_periodic_model(d, cell, section, mo1, o.tiles));
            own.push_back(std::make_unique<Models>(d, cell, section, mo1, units.back(),
                                                   std::max(1, o.tiles)));
        }
        std::vector<std::thread> pool;
        for (int t = 1; t < nthreads; ++t)
            pool.emplace_back(work, std::ref(*own[static_cast<std::size_t>(t - 1)]));
        work(first);
        for (auto& th : pool)
            th.join();
        unit.network->set_assembly_threads(mo.threads);
    }
    if (error)
        std::rethrow_exception(error);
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
    res.iterations = total;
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
            "each direction loaded from rest in the plane; the 3D Hessian of the cell and " +
            (by_waves ? "its Bloch waves of " + sc + " cells" : "of " + sc + " cells") +
            " checked at its planar equilibrium: " +
            (in_3d == 0 ? std::string("stable in every direction")
                        : "unstable in " + n3 +
                              " directions, solved in 3D from the last stable load step");
    }
}

} // namespace pdw::sim::detail

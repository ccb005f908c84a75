// Simulator benchmarks (a timed run, not ctest): Newton on a 20 x 20 grid patch split into
// assembly, factorisation and solve (patch); one iteration's parts by term, reference against
// closed forms, 1 and 2 threads (assembly); the scaling curve of grid, squares and circles
// patches (scaling; scaling-large: the grid at 0.5 mm edges to 6.5 x 10^5 DoFs); the authors'
// periodic 20 x 20 grid at 10 % strain (authors); all 200 directions of the example cells at
// small strain and at 10 % (preview), continued between anchors and all loaded from rest.
// Usage: bench_sim [section ...] (default: all but scaling-large); bench_sim pull N [--steps]
// [--solver NAME] (an N x N fused diagonal pull: time, parts per iteration, peak memory; with
// --steps each load step's iterations and residuals; a linear solver other than the default);
// bench_sim assembly-loop [N [fused|sliding]] (the 20 x 20 final states' assembly N times on
// one thread, for a profiler).
#include "design/design.hpp"
#include "design/strand_graph.hpp"
#include "job/job.hpp"
#include "sim/homogenize.hpp"
#include "sim/linear_solver.hpp"
#include "sim/network.hpp"
#include "sim/simulate.hpp"
#include "support/pull_design.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <limits>
#include <string>
#include <sys/resource.h>

using namespace pdw;

namespace {

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// Newton iterations and seconds of assembly, factorisation and solve over a simulation's steps.
struct NewtonTotals {
    int iterations = 0;
    double assembly_s = 0, factor_s = 0, solve_s = 0;
};
NewtonTotals newton_totals(const sim::SimulationResult& r) {
    NewtonTotals t;
    for (const auto& st : r.steps) {
        t.iterations += st.newton.iterations;
        t.assembly_s += st.newton.assembly_s;
        t.factor_s += st.newton.factor_s;
        t.solve_s += st.newton.solve_s;
    }
    return t;
}

std::string grid20(const char* connections, const char* extra) {
    return std::string(R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": 20,
      "columns": 20, "pitch_mm": 4, "overhang_mm": 4, "connections": )") +
           connections + "}]" + extra + "}";
}

// The 20 x 20 patch pulled along its diagonal (corner held, the opposite corner moved 3 mm).
const char* const PULL20 = R"(, "simulation": {"steps": 10,
  "fix": [{"region": {"min_mm": [-39, -39], "max_mm": [-37, -37]}}],
  "displace": [{"region": {"min_mm": [37, 37], "max_mm": [39, 39]}, "by_mm": [3, 3]}]})";
const char* const PULL20_CONNECTIONS[] = {R"({"default": "fused"})",
                                          R"({"default": "sliding", "slider": "vertical"})"};

// The 20 x 20 pull with these connections, simulated to its final state.
sim::SimulationResult pull20_final_state(const char* connections) {
    auto d = design::parse_design(grid20(connections, PULL20), "bench.json");
    auto g = design::build_strand_graph(d);
    return sim::simulate(g, *d.simulation, sim::Section{});
}

// The factorisations timed: CHOLMOD's simplicial on one thread (the issue's "on one core"), as
// Newton runs it (threads 0: two from 10^7 flops; ours from 10^8), CHOLMOD's simplicial on
// two threads, ours on one and on two, and CHOLMOD's supernodal.
constexpr double NEVER = std::numeric_limits<double>::infinity();
constexpr double DEFAULT = -1;
struct SolverRun {
    sim::LinearSolverKind kind;
    int threads;
    double own_from; ///< set_own_supernodal's flops (DEFAULT: left as it is)
};
const SolverRun SOLVER_RUNS[] = {{sim::LinearSolverKind::CholmodSimplicial, 1, NEVER},
                                 {sim::LinearSolverKind::CholmodSimplicial, 0, DEFAULT},
                                 {sim::LinearSolverKind::CholmodSimplicial, 0, NEVER},
                                 {sim::LinearSolverKind::CholmodSimplicial, 1, 0},
                                 {sim::LinearSolverKind::CholmodSimplicial, 0, 0},
                                 {sim::LinearSolverKind::CholmodSupernodal, 0, DEFAULT}};
constexpr int SOLVER_RUN_COUNT = static_cast<int>(std::size(SOLVER_RUNS));
/// A solver as the run says.
void configure(sim::SparseSolver& solver, const SolverRun& run) {
    solver.set_threads(run.threads);
    if (run.own_from != DEFAULT)
        solver.set_own_supernodal(run.own_from);
}
const char* run_name(const SolverRun& run) {
    if (run.kind == sim::LinearSolverKind::CholmodSupernodal)
        return "cholmod-supernodal";
    if (run.own_from == DEFAULT)
        return "as Newton";
    return run.own_from == NEVER ? "cholmod simplicial" : "ours";
}

void patch_newton() {
    std::printf("20 x 20 grid patch, diagonal pull by 3 mm (corner held), 10 load steps:\n");
    std::printf("  %-8s %6s %6s %6s %9s %9s %9s %9s %8s\n", "", "model", "DoFs", "iters",
                "assemble", "factor", "solve", "per iter", "total");
    for (const char* conn : PULL20_CONNECTIONS) {
        auto d = design::parse_design(grid20(conn, PULL20), "bench.json");
        auto g = design::build_strand_graph(d);
        double t0 = now_s();
        auto r = sim::simulate(g, *d.simulation, sim::Section{});
        double total = now_s() - t0;
        const auto [it, a, f, s] = newton_totals(r);
        std::printf("  %-8s %6s %6zu %6d %8.1fms %8.1fms %8.1fms %8.1fms %7.2fs%s\n",
                    std::strstr(conn, "fused") ? "fused" : "sliding", r.model.c_str(), r.free_dofs,
                    it, 1e3 * a / it, 1e3 * f / it, 1e3 * s / it, 1e3 * total / it, total,
                    r.converged ? "" : "  (NOT CONVERGED)");
    }
}

// Best of `reps` wall times of f(), seconds.
template <class F> double best_of(int reps, F&& f) {
    double best = 1e300;
    for (int i = 0; i < reps; ++i) {
        double t0 = now_s();
        f();
        best = std::min(best, now_s() - t0);
    }
    return best;
}

// One Newton iteration's parts on a model's current state: assembly by term, with the DoF
// jets (the reference) and the input jets, on 1 and 2 threads; the floor under any assembly
// (the energy's values and the assembly's memory traffic); factorisation and solve.
void iteration_parts(sim::RodNetwork& net, const char* what) {
    std::vector<double> g, h;
    auto assemble = [&](unsigned mask, bool reference, int threads) {
        net.restrict_assembly(mask);
        net.use_reference_derivatives(reference);
        net.set_assembly_threads(threads);
        double t = best_of(5, [&] { net.derivatives(g, h); });
        net.restrict_assembly(~0u);
        net.use_reference_derivatives(false);
        net.set_assembly_threads(0);
        return 1e3 * t;
    };
    using sim::Term;
    auto bit = [](Term t) { return 1u << static_cast<int>(t); };
    std::printf("  %-22s %7zu DoFs   assembly (ms, 1 thread) all %7.2f = stretch %6.2f + bend "
                "%6.2f + joint %6.2f + sliding %5.2f;  DoF jets %7.2f;  2 threads %7.2f\n",
                what, net.size(), assemble(~0u, false, 1), assemble(bit(Term::Stretch), false, 1),
                assemble(bit(Term::Bend), false, 1), assemble(bit(Term::Joint), false, 1),
                assemble(bit(Term::SlideLimit) | bit(Term::Regularizer), false, 1),
                assemble(~0u, true, 1), assemble(~0u, false, 2));
    // The floor of any assembly into this storage, on one thread: the energy (the values every
    // derivative needs) and the assembly's memory traffic without its arithmetic.
    net.set_assembly_threads(1);
    const double energy_ms = 1e3 * best_of(5, [&] { (void)net.value(); });
    const double traffic_ms = 1e3 * best_of(5, [&] { net.assembly_traffic(g, h); });
    net.set_assembly_threads(0);
    double entries = 0;
    for (double v : h)
        entries += v;
    std::printf("  %-22s floor (ms, 1 thread): energy %.2f + traffic %.2f (%.0f stencil entries "
                "into %zu slots) = %.2f\n",
                "", energy_ms, traffic_ms, entries, h.size(), energy_ms + traffic_ms);
    net.derivatives(g, h);
    for (const SolverRun& run : SOLVER_RUNS) {
        sim::SparseSolver solver(run.kind);
        configure(solver, run);
        double ta = best_of(1, [&] { solver.analyze(net.pattern()); });
        std::vector<double> shift;
        if (!solver.factorize(h, shift)) // not at a minimum: shifted as Newton would
            shift.assign(net.size(), 1e-6);
        double tf = best_of(3, [&] { solver.factorize(h, shift); });
        std::vector<double> x;
        double ts = best_of(3, [&] { solver.solve(g, x); });
        const std::string name =
            std::string(run_name(run)) + (solver.factor_threads() == 2 ? ", 2 thr" : ", 1 thr");
        std::printf("  %-22s %-24s analysis %7.1f ms, factorisation %7.2f ms, solve %6.2f ms, "
                    "nnz(H) %zu, nnz(L) %.0f (%s)\n",
                    "", name.c_str(), 1e3 * ta, 1e3 * tf, 1e3 * ts, net.pattern().row.size(),
                    solver.factor_nonzeros(), solver.ordering().c_str());
    }
}

// One n x n fused grid pulled along its diagonal (the 20 x 20 pull at the same strain): time,
// iterations, the per-iteration parts and the peak memory of this process.
void pull(int n, bool steps, const char* solver) {
    const std::string json = test::diagonal_pull_json(n);
    auto d = design::parse_design(json, "bench.json");
    auto g = design::build_strand_graph(d);
    double t0 = now_s();
    sim::SimulationOptions o;
    if (solver && !sim::parse_linear_solver(solver, o.newton.linear_solver)) {
        std::fprintf(stderr, "unknown linear solver %s\n", solver);
        return;
    }
    auto r = sim::simulate(g, *d.simulation, sim::Section{}, o);
    double total = now_s() - t0;
    const auto [it, a, f, s] = newton_totals(r);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("%d x %d fused diagonal pull: %s, %zu free DoFs, %d iterations, %.1f ms assembly + "
                "%.1f ms factorisation + %.1f ms solve per iteration, %.2f s in all, peak memory "
                "%.0f MB%s\n",
                n, n, r.model.c_str(), r.free_dofs, it, 1e3 * a / it, 1e3 * f / it, 1e3 * s / it,
                total, static_cast<double>(ru.ru_maxrss) / 1024.0,
                r.converged ? "" : "  (NOT CONVERGED)");
    if (steps) // where the iterations go: per load step, with its residuals (N)
        for (const auto& st : r.steps) {
            std::printf("  load %6.3f from %-7s: %3d iterations, %2d regularised, %d "
                        "perturbations, tolerance %.1e N%s; residuals",
                        st.load_factor, sim::to_string(st.predictor), st.newton.iterations,
                        st.newton.regularized_steps, st.newton.perturbations, st.newton.tolerance,
                        st.newton.converged ? "" : " (failed)");
            for (double res : st.newton.residual_history)
                std::printf(" %.0e", res);
            std::printf("\n");
        }
}

// The scaling curve: a patch of n x n of each pattern at its rest state, all DoFs free (3D)
// and in plane; per size: DoFs, assembly on 1 and 2 threads (after a first assembly, which
// builds the pattern), the analysis (as Newton runs it), the factorisations of SOLVER_RUNS
// (each after a first factorisation, which starts from the symbolic factor; of the rest Hessian
// shifted by 1e-8 of the lumped stiffness: a free patch has rigid modes), solve, nonzeros of
// the Hessian and of its factor (the ordering Newton's analysis keeps), peak memory so far.
void scaling(bool large) {
    std::printf("\nscaling (rest state, all DoFs free, 1 mm edges); ms per iteration's part:\n");
    std::printf("%-8s %-6s %4s %8s %9s %9s %9s %9s %9s %9s %9s %9s %9s %7s %10s %11s %7s\n",
                "pattern", "model", "n", "DoFs", "asm 1t", "asm 2t", "analysis", "simpl. 1t",
                "Newton", "simpl. 2t", "ours 1t", "ours 2t", "supernod.", "solve", "nnz(H)",
                "nnz(L)", "MB");
    struct Pattern {
        const char* name;
        const char* json; // %d: rows and columns
        std::vector<int> sizes;
        double edge_mm = 1.0;
    };
    const Pattern patterns[] = {
        {"grid",
         R"({"pdwcam": 1, "printer": "prusa-xl", "patterns": [{"type": "grid", "id": "g",
            "rows": %d, "columns": %d, "pitch_mm": 4, "overhang_mm": 4,
            "connections": {"default": "fused"}}]})",
         {2, 5, 10, 20, 40, 80, 100}},
        {"squares",
         R"({"pdwcam": 1, "printer": "prusa-xl", "patterns": [{"type": "squares", "id": "q", "rows": %d, "columns": %d,
            "side_mm": 12, "overlap": 0.3, "interleaved": true,
            "connections": {"default": "fused"}}]})",
         {1, 2, 5, 10, 20}},
        {"circles",
         R"({"pdwcam": 1, "printer": "prusa-xl", "patterns": [{"type": "circles", "id": "c", "rows": %d, "columns": %d,
            "radius_mm": 8, "overlap": 0.1, "connections": {"default": "fused"}}]})",
         {1, 2, 5, 10, 20}},
    };
    // `scaling-large`: the 100 x 100 pull's resolution (0.5 mm edges, 6.5 x 10^5 DoFs in 3D),
    // where the supernodal factorisation's advantage shows.
    const Pattern fine{"grid/0.5",
                       R"({"pdwcam": 1, "printer": "prusa-xl", "patterns": [{"type": "grid",
            "id": "g", "rows": %d, "columns": %d, "pitch_mm": 4, "overhang_mm": 4,
            "connections": {"default": "fused"}}]})",
                       {50, 100},
                       0.5};
    std::vector<Pattern> chosen(std::begin(patterns), std::end(patterns));
    if (large)
        chosen = {fine};
    for (const Pattern& pat : chosen)
        for (int n : pat.sizes) {
            char json[1024];
            std::snprintf(json, sizeof json, pat.json, n, n);
            design::Design d;
            try {
                d = design::parse_design(json, "bench.json");
            } catch (const std::exception& e) {
                std::printf("%-8s %4d: %s\n", pat.name, n, e.what());
                continue;
            }
            auto g = design::build_strand_graph(d);
            sim::ModelOptions mo;
            mo.max_edge_mm = pat.edge_mm;
            auto net = sim::build_patch_model(g, sim::Section{}, mo);
            for (bool planar : {false, true}) {
                std::vector<char> free(net->dof_count(), 1);
                if (planar)
                    for (std::size_t i = 0; i < free.size(); ++i) {
                        const auto k = net->kind(i);
                        free[i] = !(k == sim::DofKind::Z || k == sim::DofKind::Twist ||
                                    k == sim::DofKind::JointX || k == sim::DofKind::JointY);
                    }
                net->set_free(free);
                std::vector<double> gr, h, dscale, x;
                const int reps = net->size() > 200000 ? 1 : 3;
                double a1 = 0, a2 = 0;
                // Each timed after a first call: it builds the pattern, the threads' buffers.
                net->set_assembly_threads(1);
                net->derivatives(gr, h);
                a1 = best_of(reps, [&] { net->derivatives(gr, h); });
                net->set_assembly_threads(2);
                net->derivatives(gr, h);
                a2 = best_of(reps, [&] { net->derivatives(gr, h); });
                net->set_assembly_threads(0);
                net->scale(dscale);
                std::vector<double> shift(dscale.size());
                for (std::size_t i = 0; i < shift.size(); ++i)
                    shift[i] = 1e-8 * dscale[i];
                double tf[SOLVER_RUN_COUNT] = {}, ta = 0, ts = 0, lnz = 0;
                int k = 0;
                for (const SolverRun& run : SOLVER_RUNS) {
                    sim::SparseSolver solver(run.kind);
                    configure(solver, run);
                    const double t = best_of(1, [&] { solver.analyze(net->pattern()); });
                    // After a first factorisation (from the symbolic factor, on one thread).
                    bool ok = solver.factorize(h, shift);
                    tf[k] = best_of(reps, [&] { ok = solver.factorize(h, shift) && ok; });
                    if (!ok)
                        tf[k] = -1;
                    if (k == 1) { // as Newton runs it
                        ta = t;
                        lnz = solver.factor_nonzeros();
                        ts = best_of(reps, [&] { solver.solve(gr, x); });
                    }
                    ++k;
                }
                rusage ru{};
                getrusage(RUSAGE_SELF, &ru);
                std::printf("%-8s %-6s %4d %8zu %9.2f %9.2f %9.1f", pat.name,
                            planar ? "planar" : "3d", n, net->size(), 1e3 * a1, 1e3 * a2, 1e3 * ta);
                for (double t : tf)
                    std::printf(" %9.2f", 1e3 * t);
                std::printf(" %7.2f %10zu %11.0f %7.0f\n", 1e3 * ts, net->pattern().row.size(), lnz,
                            static_cast<double>(ru.ru_maxrss) / 1024.0);
                std::fflush(stdout);
            }
        }
}

void assembly_parts() {
    std::printf("\none Newton iteration's parts at the final state of the 20 x 20 diagonal "
                "pulls (best of 5):\n");
    for (const char* conn : PULL20_CONNECTIONS) {
        auto r = pull20_final_state(conn);
        std::string what =
            std::string(std::strstr(conn, "fused") ? "fused" : "sliding") + ", " + r.model;
        iteration_parts(*r.network, what.c_str());
    }
}

// The final states' assembly on one thread, repeated for a profiler (perf record): no other
// work in the loop, so the profile is the closed forms' alone; then the energy as often (what
// the line search and the predictors evaluate), against it.
void assembly_loop(int repeats, const char* only) {
    for (const char* conn : PULL20_CONNECTIONS) {
        if (only && !std::strstr(conn, only))
            continue;
        auto r = pull20_final_state(conn);
        r.network->set_assembly_threads(1);
        std::vector<double> g, h;
        double t0 = now_s();
        for (int i = 0; i < repeats; ++i)
            r.network->derivatives(g, h);
        const double assembly_ms = 1e3 * (now_s() - t0) / repeats;
        double e = 0;
        t0 = now_s();
        for (int i = 0; i < repeats; ++i)
            e += r.network->value();
        const double energy_ms = 1e3 * (now_s() - t0) / repeats;
        std::printf("%s, %s: %d assemblies on one thread, %.2f ms each; %d energies, %.2f ms each "
                    "(%.0f %% of an assembly; mean %.6g N mm)\n",
                    std::strstr(conn, "fused") ? "fused" : "sliding", r.model.c_str(), repeats,
                    assembly_ms, repeats, energy_ms, 100 * energy_ms / assembly_ms, e / repeats);
    }
}

void authors_comparison() {
    std::printf("\nperiodic 20 x 20 grid (tiles of the 4 mm cell), 10 %% strain, one direction "
                "(authors: sliding 46 s at 0 deg, 175 s at 45 deg; fused 2.8 s / 2.0 s); planar, "
                "and with the 3D check (a 2 x 2 supercell of the 20 x 20 domain):\n");
    for (const char* conn :
         {R"({"default": "fused"})", R"({"default": "sliding", "slider": "vertical"})"})
        for (double theta : {0.0, 45.0})
            for (auto kind : {design::SimModel::Planar, design::SimModel::Auto}) {
                auto d = design::parse_design(grid20(conn, ""), "bench.json");
                sim::HomogenizationOptions o;
                o.strain = 0.1;
                o.tiles = 20;
                o.max_edge_mm = 1.0; // the authors' resolution: 4 edges per 4 mm link
                o.thetas_deg = {theta};
                o.model_kind = kind;
                double t0 = now_s();
                auto r = sim::homogenize(d, sim::Section{}, o);
                double t = now_s() - t0;
                bool fused = std::strstr(conn, "fused") != nullptr;
                double ref = fused ? (theta == 0 ? 2.8 : 2.0) : (theta == 0 ? 46 : 175);
                std::printf("  %-8s %4.0f deg %-7s %6zu free DoFs, %4d Newton iterations, E = "
                            "%8.3f N/mm, %6.2f s  (authors %6.1f s: %5.0fx)%s\n",
                            fused ? "fused" : "sliding", theta,
                            kind == design::SimModel::Planar ? "planar" : "auto", r.free_dofs,
                            r.samples[0].iterations, r.samples[0].e_n_per_mm, t, ref, ref / t,
                            r.converged ? "" : "  NOT CONVERGED");
            }
}

void preview_cells() {
    std::printf("\nall 200 directions, small strain (job::preview, as `pdwcam preview`), one "
                "core:\n");
    for (const char* name :
         {"grid-fused-20x20", "grid-sliding-20x20", "fig4-cell-one-fused", "squares-type1",
          "squares-type3", "circles-fused", "circles-sliding"}) {
        auto d =
            design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name + ".json");
        double best = 1e9;
        sim::HomogenizationResult r;
        for (int rep = 0; rep < 5; ++rep) {
            double t0 = now_s();
            r = job::preview(d, sim::HomogenizationOptions{});
            best = std::min(best, now_s() - t0);
        }
        std::printf("  %-22s %-34s %6zu free DoFs %8.1f ms (%6.3f ms per direction)\n", name,
                    r.cell.description().c_str(), r.free_dofs, 1e3 * best,
                    1e3 * best / static_cast<double>(r.samples.size()));
    }
    std::printf("\nfinite strain 10 %%, all 200 directions with the 3D checks (job::preview, as "
                "`pdwcam preview --strain 0.1 -j1`): anchors loaded from rest and the directions "
                "between continued (default), against every direction loaded from rest "
                "(--anchor-spacing 0), one core, one after the other:\n");
    for (const char* name :
         {"grid-fused-20x20", "grid-sliding-20x20", "fig4-cell-one-fused", "squares-type1",
          "squares-type2", "squares-type3", "squares-type4", "circles-fused", "circles-sliding"}) {
        auto d =
            design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name + ".json");
        sim::HomogenizationOptions o;
        o.strain = 0.1;
        double t[2];
        sim::HomogenizationResult r[2];
        for (int rest = 0; rest < 2; ++rest) {
            o.anchor_spacing_deg = rest ? 0 : sim::HomogenizationOptions{}.anchor_spacing_deg;
            const double t0 = now_s();
            r[rest] = job::preview(d, o);
            t[rest] = now_s() - t0;
        }
        double de = 0;
        const double emax = r[1].e_max();
        for (std::size_t k = 0; k < r[0].samples.size() && k < r[1].samples.size(); ++k)
            if (r[0].samples[k].converged && r[1].samples[k].converged)
                de = std::max(
                    de, std::abs(r[0].samples[k].e_n_per_mm - r[1].samples[k].e_n_per_mm) / emax);
        int in_3d = 0;
        for (const auto& smp : r[0].samples)
            in_3d += smp.model == "3d" ? 1 : 0;
        std::printf("  %-22s %6.2f s (%3d solved: %3d from rest, %3d continued; %6ld Newton "
                    "iterations, %d in 3D)  all from rest %6.2f s (%6ld iterations): %4.1fx, "
                    "largest |dE| / E_max %.1e%s\n",
                    name, t[0], r[0].solved_directions, r[0].rest_directions,
                    r[0].solved_directions - r[0].rest_directions, r[0].iterations, in_3d, t[1],
                    r[1].iterations, t[1] / t[0], de,
                    r[0].converged && r[1].converged ? "" : "  NOT CONVERGED");
    }
}

} // namespace

int main(int argc, char** argv) {
    if (argc >= 3 && std::strcmp(argv[1], "pull") == 0) {
        bool steps = false;
        const char* solver = nullptr;
        for (int i = 3; i < argc; ++i) {
            if (std::strcmp(argv[i], "--steps") == 0)
                steps = true;
            else if (std::strcmp(argv[i], "--solver") == 0 && i + 1 < argc)
                solver = argv[++i];
        }
        pull(std::atoi(argv[2]), steps, solver);
        return 0;
    }
    if (argc >= 2 && std::strcmp(argv[1], "assembly-loop") == 0) {
        assembly_loop(argc >= 3 ? std::atoi(argv[2]) : 500, argc >= 4 ? argv[3] : nullptr);
        return 0;
    }
    auto want = [&](const char* s) {
        if (argc < 2)
            return true;
        for (int i = 1; i < argc; ++i)
            if (std::strcmp(argv[i], s) == 0)
                return true;
        return false;
    };
    if (want("patch"))
        patch_newton();
    if (want("assembly"))
        assembly_parts();
    if (want("scaling"))
        scaling(false);
    if (argc >= 2 && want("scaling-large"))
        scaling(true);
    if (want("authors"))
        authors_comparison();
    if (want("preview"))
        preview_cells();
    return 0;
}

// The paper's behaviour (Figs. 3 and 9) and the cases that break plain Newton: a zero-stiffness
// mechanism, a symmetric state that must buckle, a fused joint rotated past 90 degrees, and
// sliding limits switching on. Each robustness case also runs the naive method (full Newton
// steps, no regularisation, no line search) to show what it does.
#include "design/design.hpp"
#include "sim/continuation.hpp"
#include "sim/network.hpp"
#include "sim/report.hpp"
#include "sim/simulate.hpp"
#include "sim_fixtures.hpp"
#include "support/pull_design.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <utility>

namespace pdw::sim {
namespace {

const Section SEC{};

struct ExampleRun {
    design::Design design;
    design::StrandGraph graph;
    SimulationResult result;
};

ExampleRun run_example(const std::string& name, bool naive = false,
                       bool reference_derivatives = false) {
    ExampleRun r;
    r.design = design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name);
    r.graph = design::build_strand_graph(r.design);
    SimulationOptions o = naive ? test::plain_newton() : SimulationOptions{};
    o.model.reference_derivatives = reference_derivatives;
    r.result = simulate(r.graph, *r.design.simulation, SEC, o);
    return r;
}

ExampleRun run_example(const std::string& name, const SimulationOptions& o,
                       design::SimModel model = design::SimModel::Auto) {
    ExampleRun r;
    r.design = design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name);
    r.graph = design::build_strand_graph(r.design);
    r.design.simulation->model = model;
    r.result = simulate(r.graph, *r.design.simulation, SEC, o);
    return r;
}

// The largest difference of two runs' node positions (z compared in magnitude: a buckled state
// and its mirror image are the same answer) and the largest displacement.
std::pair<double, double> position_difference(const SimulationResult& a,
                                              const SimulationResult& b) {
    double diff = 0, disp = 0;
    const auto& nodes = b.network->nodes();
    for (std::size_t i = 0; i < nodes.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double x = a.network->state()[3 * i + c], y = b.network->state()[3 * i + c];
            diff = std::max(diff, c == 2 ? std::abs(std::abs(x) - std::abs(y)) : std::abs(x - y));
            const double rest = c == 0   ? nodes[i].rest.x
                                : c == 1 ? nodes[i].rest.y
                                         : nodes[i].rest.z;
            disp = std::max(disp, std::abs(y - rest));
        }
    return {diff, disp};
}

// The load path's shortcuts change the cost, not the answer: the tangent predictor (a run's
// first step, and the steps where it starts lower than the secant: the fused pull's buckled
// steps, fewer iterations in all), and, for the fused pull that buckles, auto's planar path
// with its early out-of-plane checks and its 3D continuation from the first unstable planar
// state against the 3D model solved from rest.
// The fused pull's states are compared at 1e-3 of the default tolerance: at the default, its
// buckled soft modes are fixed by the residual only to ~1e-6 of the displacement (its two paths
// end 1.2e-6 apart there, 5e-12 at 1e-3 of it).
TEST(Behaviour, LoadPathShortcutsReachTheSameState) {
    for (const char* name :
         {"diagonal-pull-fused-8x8.json", "diagonal-pull-sliding-8x8.json", "actuation.json"}) {
        SimulationOptions no_tangent, tight, tight_no_tangent;
        no_tangent.tangent_predictor = false;
        tight.tolerance_scale = 1e-3;
        tight_no_tangent = no_tangent;
        tight_no_tangent.tolerance_scale = 1e-3;
        ExampleRun fast = run_example(name, SimulationOptions{});
        ExampleRun plain = run_example(name, no_tangent);
        ASSERT_TRUE(fast.result.converged) << name << ": " << fast.result.reason;
        ASSERT_TRUE(plain.result.converged) << name << ": " << plain.result.reason;
        {
            // Where something slides there is no tangent: the same run.
            const bool fused = std::string(name) == "diagonal-pull-fused-8x8.json";
            ExampleRun ta, tb;
            const SimulationResult *a = &fast.result, *b = &plain.result;
            if (fused) {
                ta = run_example(name, tight);
                tb = run_example(name, tight_no_tangent);
                a = &ta.result;
                b = &tb.result;
            }
            ASSERT_TRUE(a->converged) << name << ": " << a->reason;
            ASSERT_TRUE(b->converged) << name << ": " << b->reason;
            auto [diff, disp] = position_difference(*a, *b);
            EXPECT_GT(disp, 0.1) << name;
            EXPECT_LT(diff, 1e-6 * disp) << name << ": " << diff << " mm of " << disp;
        }
        // Fewer on the stiff fused patch; a mechanism's first step (the sliding pull) is set by
        // its sliding, and no worse.
        const int with = fast.result.steps.front().newton.iterations,
                  without = plain.result.steps.front().newton.iterations;
        EXPECT_LE(with, without) << name;
        auto total = [](const SimulationResult& r) {
            int it = 0;
            for (const auto& st : r.steps)
                it += st.newton.iterations;
            return it;
        };
        for (const auto& st : plain.result.steps) {
            EXPECT_NE(st.predictor, Predictor::Tangent) << name;
            EXPECT_NE(st.predictor, Predictor::Combined) << name;
        }
        if (std::string(name) == "diagonal-pull-fused-8x8.json") {
            EXPECT_LT(with, without) << name;
            // The buckled 3D steps (the last three) start from the tangent (or from the plane
            // it spans with the secant), in fewer iterations.
            const auto& steps = fast.result.steps;
            ASSERT_GE(steps.size(), 3u);
            for (std::size_t k = steps.size() - 3; k < steps.size(); ++k)
                EXPECT_TRUE(steps[k].predictor == Predictor::Tangent ||
                            steps[k].predictor == Predictor::Combined)
                    << k << ": " << to_string(steps[k].predictor);
            EXPECT_LT(total(fast.result), total(plain.result)) << name;
        } else {
            EXPECT_LE(total(fast.result), total(plain.result)) << name;
        }
    }
    ExampleRun autom = run_example("diagonal-pull-fused-8x8.json", SimulationOptions{});
    ExampleRun full =
        run_example("diagonal-pull-fused-8x8.json", SimulationOptions{}, design::SimModel::Full3D);
    ASSERT_TRUE(full.result.converged) << full.result.reason;
    EXPECT_EQ(autom.result.model, "3d");
    EXPECT_NE(autom.result.model_reason.find("along the buckling mode"), std::string::npos)
        << autom.result.model_reason;
    auto [diff, disp] = position_difference(autom.result, full.result);
    EXPECT_LT(diff, 1e-6 * disp) << diff << " mm of " << disp;
}

// Where auto's planar path turns unstable, the 3D continuation's first step leaves the first
// unstable planar state along the lowest mode of its out-of-plane block (the 3D Hessian is
// block diagonal at a planar state), found without searching the 3D Hessian's shift: the same
// escape, the same iterations and the same state as with the mode found on the 3D Hessian.
TEST(Behaviour, SaddleModeFromTheOutOfPlaneBlockLeavesTheSameWay) {
    SimulationOptions block, full;
    full.saddle_mode_from_block = false;
    ExampleRun a = run_example("diagonal-pull-fused-8x8.json", block);
    ExampleRun b = run_example("diagonal-pull-fused-8x8.json", full);
    ASSERT_TRUE(a.result.converged) << a.result.reason;
    ASSERT_TRUE(b.result.converged) << b.result.reason;
    ASSERT_EQ(a.result.model, "3d");
    ASSERT_EQ(a.result.steps.size(), b.result.steps.size());
    int escapes = 0;
    for (std::size_t k = 0; k < a.result.steps.size(); ++k) {
        const NewtonReport &na = a.result.steps[k].newton, &nb = b.result.steps[k].newton;
        EXPECT_EQ(na.perturbations, nb.perturbations) << k;
        EXPECT_EQ(na.iterations, nb.iterations) << k;
        escapes += na.perturbations;
        // The escape's step: two factorisations of the 3D Hessian for the saddle (H
        // indefinite, H + mu D not) instead of the shift's search (the ladder, three
        // bisections: ten or more).
        if (na.perturbations > 0)
            EXPECT_LE(na.factorizations + 8, nb.factorizations) << k;
        else
            EXPECT_EQ(na.factorizations, nb.factorizations) << k;
    }
    EXPECT_EQ(escapes, 1);
    auto [diff, disp] = position_difference(a.result, b.result);
    EXPECT_GT(disp, 1.0);
    EXPECT_LT(diff, 1e-9 * disp) << diff << " mm of " << disp;
}

// The quadratic through six energies of a plane recovers its minimum (its gradient vanishes
// there), and refuses a saddle and a sample that is not finite.
TEST(Continuation, PlaneMinimumOfAQuadraticIsExact) {
    const double c = 3, p = 2, q = -1, A = 4, B = 1, C = 3;
    auto E = [&](double a, double b) {
        return c + p * a + q * b + (A * a * a + 2 * B * a * b + C * b * b) / 2;
    };
    std::array<double, 6> e = {E(0, 0), E(1, 0), E(0, 1), E(2, 0), E(0, 2), E(1, 1)};
    double a = 0, b = 0;
    ASSERT_TRUE(plane_minimum(e, a, b));
    EXPECT_NEAR(p + A * a + B * b, 0, 1e-12);
    EXPECT_NEAR(q + B * a + C * b, 0, 1e-12);
    EXPECT_LT(E(a, b), std::min({e[0], e[1], e[2], e[3], e[4], e[5]}));
    const double Bs = 5; // A C < Bs^2: a saddle
    auto S = [&](double x, double y) {
        return x * p + y * q + (A * x * x + 2 * Bs * x * y + C * y * y) / 2;
    };
    EXPECT_FALSE(plane_minimum({S(0, 0), S(1, 0), S(0, 1), S(2, 0), S(0, 2), S(1, 1)}, a, b));
    e[3] = INFINITY;
    EXPECT_FALSE(plane_minimum(e, a, b));
}

using pdw::test::diagonal_pull_json;

// The combined predictor (the lowest point of the plane the tangent and the secant span)
// changes the cost, not the answer: the 16 x 16 fused pull's buckled steps start from it, in
// fewer iterations in all, to the same state (compared at 1e-3 of the tolerance, where the
// buckled soft modes are determined).
TEST(Behaviour, CombinedPredictorReachesTheSameStateSooner) {
    auto d = design::parse_design(diagonal_pull_json(16), "pull16.json");
    auto g = design::build_strand_graph(d);
    SimulationOptions with, without;
    without.combined_predictor = false;
    auto total = [](const SimulationResult& r) {
        int it = 0;
        for (const auto& st : r.steps)
            it += st.newton.iterations;
        return it;
    };
    auto a = simulate(g, *d.simulation, SEC, with), b = simulate(g, *d.simulation, SEC, without);
    ASSERT_TRUE(a.converged) << a.reason;
    ASSERT_TRUE(b.converged) << b.reason;
    EXPECT_EQ(a.model, "3d");
    int combined = 0;
    for (const auto& st : a.steps)
        combined += st.predictor == Predictor::Combined;
    for (const auto& st : b.steps)
        EXPECT_NE(st.predictor, Predictor::Combined);
    EXPECT_GE(combined, 3);
    EXPECT_LT(total(a), total(b));
    with.tolerance_scale = without.tolerance_scale = 1e-3;
    a = simulate(g, *d.simulation, SEC, with);
    b = simulate(g, *d.simulation, SEC, without);
    ASSERT_TRUE(a.converged) << a.reason;
    ASSERT_TRUE(b.converged) << b.reason;
    auto [diff, disp] = position_difference(a, b);
    EXPECT_GT(disp, 1.0);
    EXPECT_LT(diff, 1e-6 * disp) << diff << " mm of " << disp;
}

// Chord steps (the previous iteration's factor reused close to convergence) change the cost,
// not the answer: forced on, the 14 x 14 fused pull (off by default: its 3D model has fewer
// flops per Hessian entry than the 20 x 20's 56) takes 8 and needs 45 factorisations in all against
// 47, each step still ends on a factorised Hessian (a step's factorisations cover its iterations
// that were not chord steps, plus the final check), and the state is the one without them (compared
// at 1e-3 of the tolerance).
TEST(Behaviour, ChordStepsSaveFactorisationsNotAccuracy) {
    auto d = design::parse_design(diagonal_pull_json(14), "pull14.json");
    auto g = design::build_strand_graph(d);
    SimulationOptions with, without; // without: the default, off below 100 flops per entry
    with.newton.chord_above_flops_per_entry = 0;
    auto count = [](const SimulationResult& r, int NewtonReport::*field) {
        int n = 0;
        for (const auto& st : r.steps)
            n += st.newton.*field;
        return n;
    };
    auto a = simulate(g, *d.simulation, SEC, with), b = simulate(g, *d.simulation, SEC, without);
    ASSERT_TRUE(a.converged) << a.reason;
    ASSERT_TRUE(b.converged) << b.reason;
    EXPECT_EQ(a.model, "3d");
    EXPECT_GE(count(a, &NewtonReport::chord_steps), 3);
    EXPECT_EQ(count(b, &NewtonReport::chord_steps), 0);
    EXPECT_LT(count(a, &NewtonReport::factorizations), count(b, &NewtonReport::factorizations));
    for (const auto& st : a.steps)
        EXPECT_GE(st.newton.factorizations, st.newton.iterations - st.newton.chord_steps + 1)
            << "load " << st.load_factor;
    EXPECT_NE(simulation_summary(a).find(" chord steps"), std::string::npos);
    EXPECT_EQ(simulation_summary(b).find(" chord steps"), std::string::npos);
    EXPECT_NE(simulation_json(a, "pull14").find("\"chord_iterations\""), std::string::npos);
    with.tolerance_scale = without.tolerance_scale = 1e-3;
    a = simulate(g, *d.simulation, SEC, with);
    b = simulate(g, *d.simulation, SEC, without);
    ASSERT_TRUE(a.converged) << a.reason;
    ASSERT_TRUE(b.converged) << b.reason;
    EXPECT_GE(count(a, &NewtonReport::chord_steps), 1);
    auto [diff, disp] = position_difference(a, b);
    EXPECT_GT(disp, 1.0);
    EXPECT_LT(diff, 1e-6 * disp) << diff << " mm of " << disp;
}

// The assembly's closed forms reach the state the DoF-seeded jets (the
// reference, the derivatives before them) reach, to 1e-6 of the largest displacement: in 3D
// after buckling, planar along a sliding mechanism, and the actuation sheet's large slides.
TEST(Behaviour, FastDerivativesReachTheReferenceState) {
    for (const char* name :
         {"diagonal-pull-fused-8x8.json", "diagonal-pull-sliding-8x8.json", "actuation.json"}) {
        ExampleRun fast = run_example(name);
        ExampleRun ref = run_example(name, false, true);
        ASSERT_TRUE(fast.result.converged) << name << ": " << fast.result.reason;
        ASSERT_TRUE(ref.result.converged) << name << ": " << ref.result.reason;
        EXPECT_EQ(fast.result.model, ref.result.model) << name;
        const auto& a = fast.result.network->state();
        const auto& b = ref.result.network->state();
        ASSERT_EQ(a.size(), b.size());
        double diff = 0, disp = 0;
        const auto& nodes = ref.result.network->nodes();
        for (std::size_t i = 0; i < nodes.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                diff = std::max(diff, std::abs(a[3 * i + c] - b[3 * i + c]));
                const double rest = c == 0   ? nodes[i].rest.x
                                    : c == 1 ? nodes[i].rest.y
                                             : nodes[i].rest.z;
                disp = std::max(disp, std::abs(b[3 * i + c] - rest));
            }
        EXPECT_GT(disp, 0.1) << name;
        EXPECT_LT(diff, 1e-6 * disp) << name << ": " << diff << " mm of " << disp;
    }
}

double max_abs_z(const SimulationResult& r) {
    double m = 0;
    for (std::size_t i = 0; i < r.network->nodes().size(); ++i)
        m = std::max(m, std::abs(r.network->state()[3 * i + 2]));
    return m;
}

double norm3(Vec3 v) {
    return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

// At the buckling saddle the second-order escape (the mode plus the in-plane field it drives)
// lands near the buckled branch, where the mode alone stops at a small amplitude and Newton
// walks the rest: the same buckled state (to 1e-6 of the largest displacement), the buckling
// step in at most half the iterations (8 x 8 fused pull: 16 -> 5).
TEST(Behaviour, SecondOrderEscapeReachesTheSameBuckledStateSooner) {
    SimulationOptions mode_only;
    mode_only.newton.second_order_escape = false;
    ASSERT_TRUE(SimulationOptions{}.newton.second_order_escape);
    ExampleRun path = run_example("diagonal-pull-fused-8x8.json", SimulationOptions{});
    ExampleRun mode = run_example("diagonal-pull-fused-8x8.json", mode_only);
    ASSERT_TRUE(path.result.converged) << path.result.reason;
    ASSERT_TRUE(mode.result.converged) << mode.result.reason;
    auto [diff, disp] = position_difference(path.result, mode.result);
    EXPECT_GT(max_abs_z(path.result), 0.1);
    EXPECT_LT(diff, 1e-6 * disp) << diff << " mm of " << disp;
    auto buckling_step = [](const SimulationResult& r) {
        for (const auto& st : r.steps)
            if (st.newton.perturbations > 0)
                return st.newton.iterations;
        return -1;
    };
    const int with = buckling_step(path.result), without = buckling_step(mode.result);
    ASSERT_GT(with, 0);
    ASSERT_GT(without, 0);
    EXPECT_LE(2 * with, without) << with << " against " << without;
}

// Paper Fig. 3: pulled along its diagonal, the fused grid resists by bending and buckles out of
// plane; the sliding grid deforms in plane (a mechanism: rotation and sliding) with < 1 % of the
// force.
TEST(Behaviour, DiagonalPullFusedBucklesSlidingStaysInPlane) {
    ExampleRun fused = run_example("diagonal-pull-fused-8x8.json");
    ExampleRun sliding = run_example("diagonal-pull-sliding-8x8.json");
    ASSERT_TRUE(fused.result.converged) << fused.result.reason;
    ASSERT_TRUE(sliding.result.converged) << sliding.result.reason;
    EXPECT_EQ(fused.result.model, "3d");
    EXPECT_NE(fused.result.model_reason.find("unstable out of plane"), std::string::npos);
    EXPECT_GT(max_abs_z(fused.result), 1.0);
    EXPECT_EQ(sliding.result.model, "planar");
    double ff = norm3(fused.result.reactions.back().force_n);
    double fs = norm3(sliding.result.reactions.back().force_n);
    EXPECT_LT(fs, 0.01 * ff) << "sliding " << fs << " N vs fused " << ff << " N";
    double slide = 0;
    for (const auto& s : sliding.result.sliding)
        slide = std::max(slide, std::abs(s.amount_mm));
    EXPECT_GT(slide, 1.0);
}

// Paper Fig. 9: a compressive axial force on the actuation strand deploys the planar sheet out
// of plane into a parabolic shape: the ring's height z(y) fits a parabola with R^2 > 0.99 and a
// sag of more than 5 mm.
TEST(Behaviour, ActuationDeploysIntoAParabola) {
    ExampleRun a = run_example("actuation.json");
    ASSERT_TRUE(a.result.converged) << a.result.reason;
    EXPECT_EQ(a.result.model, "3d");
    const auto& net = *a.result.network;
    // Least squares z = c0 + c1 y + c2 y^2 over the ring's nodes.
    double S[3][3] = {}, T[3] = {};
    std::vector<std::pair<double, double>> pts;
    for (std::size_t i = 0; i < net.nodes().size(); ++i) {
        const Node& n = net.nodes()[i];
        if (n.crossing >= 0 || a.graph.strands[n.strand].id != "ring.c1_1")
            continue;
        double y = net.state()[3 * i + 1], z = net.state()[3 * i + 2];
        pts.push_back({y, z});
        double p[3] = {1, y, y * y};
        for (int r = 0; r < 3; ++r) {
            T[r] += p[r] * z;
            for (int c = 0; c < 3; ++c)
                S[r][c] += p[r] * p[c];
        }
    }
    ASSERT_GT(pts.size(), 50u);
    auto det = [](double M[3][3]) {
        return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
               M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
               M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    };
    double coef[3];
    for (int k = 0; k < 3; ++k) {
        double M[3][3];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                M[r][c] = c == k ? T[r] : S[r][c];
        coef[k] = det(M) / det(S);
    }
    double mean = 0, ss = 0, sr = 0, ymin = 1e9, ymax = -1e9;
    for (auto [y, z] : pts)
        mean += z / static_cast<double>(pts.size());
    for (auto [y, z] : pts) {
        double f = coef[0] + coef[1] * y + coef[2] * y * y;
        ss += (z - mean) * (z - mean);
        sr += (z - f) * (z - f);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
    }
    EXPECT_GT(1 - sr / ss, 0.99);
    double sag = std::abs(coef[2]) * (ymax - ymin) * (ymax - ymin) / 4;
    EXPECT_GT(sag, 5.0);
}

// Zero-stiffness mechanism: the sliding grid pulled along its diagonal. Plain Newton (full
// steps on a nearly singular Hessian) does not converge; ours does.
TEST(Robustness, MechanismNaiveFailsOursConverges) {
    ExampleRun ours = run_example("diagonal-pull-sliding-8x8.json");
    ASSERT_TRUE(ours.result.converged) << ours.result.reason;
    ExampleRun naive = run_example("diagonal-pull-sliding-8x8.json", true);
    EXPECT_FALSE(naive.result.converged);
}

// A symmetric state that must buckle: plain Newton stays on the flat branch and stops at an
// indefinite Hessian; ours leaves it along the negative curvature.
TEST(Robustness, SymmetricStateMustBuckle) {
    ExampleRun naive = run_example("diagonal-pull-fused-8x8.json", true);
    EXPECT_FALSE(naive.result.converged);
    ExampleRun ours = run_example("diagonal-pull-fused-8x8.json");
    ASSERT_TRUE(ours.result.converged) << ours.result.reason;
}

std::string column_json(double force, const char* model) {
    char buf[1024];
    std::snprintf(buf, sizeof buf, R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "col",
      "interpolation": "polyline", "points": [[-0.25, 0], [20, 0]]}],
      "simulation": {"max_edge_mm": 0.5, "steps": 5, "model": "%s",
        "fix": [{"region": {"min_mm": [-1, -1], "max_mm": [0, 1]}}],
        "axial_forces": [{"strand": "col", "end": "end", "force_N": %.17g, "guided": false}]}})",
                  model, force);
    return buf;
}

// Euler buckling of a clamped-free column, P_cr = pi^2 EI / (2L)^2: below it the column stays
// straight, above it (1.2 P_cr) it buckles, found from the straight symmetric state.
TEST(Robustness, EulerColumnBelowAndAboveCriticalLoad) {
    const double L = 20, EI = SEC.youngs_modulus_mpa * SEC.i_in_plane();
    const double pcr = PI * PI * EI / (4 * L * L);
    for (auto [factor, buckles] : {std::pair{0.8, false}, std::pair{1.2, true}}) {
        auto d = design::parse_design(column_json(-factor * pcr, "3d"), "column.json");
        auto g = design::build_strand_graph(d);
        auto r = simulate(g, *d.simulation, SEC);
        ASSERT_TRUE(r.converged) << r.reason;
        auto naive = simulate(g, *d.simulation, SEC, test::plain_newton());
        // Plain Newton is fine below the critical load and stops at the indefinite Hessian of
        // the straight column above it.
        EXPECT_EQ(naive.converged, !buckles) << naive.reason;
        Vec3 tip = r.network->vertex_position(r.network->rods()[0].v.back());
        double lateral = std::hypot(tip.y, tip.z);
        if (buckles)
            EXPECT_GT(lateral, 2.0) << "factor " << factor;
        else
            EXPECT_LT(lateral, 1e-4) << "factor " << factor;
    }
}

// A fused joint turned by 120 degrees (past 90) about the in-plane diagonal: the ends of a fused
// cross are moved to where a rigid rotation takes them. The joint frame accumulates the
// rotation (incremental rotation vectors reset every step, no Euler angles), the free arm of
// the cross follows rigidly and no energy is stored.
TEST(Robustness, FusedJointRotatedPast90Degrees) {
    const double a = 120 * PI / 180, s2 = std::sqrt(0.5);
    const double n[3] = {s2, s2, 0};
    double Rm[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double K = 0;
            if (i == 0 && j == 1)
                K = -n[2];
            if (i == 0 && j == 2)
                K = n[1];
            if (i == 1 && j == 0)
                K = n[2];
            if (i == 1 && j == 2)
                K = -n[0];
            if (i == 2 && j == 0)
                K = -n[1];
            if (i == 2 && j == 1)
                K = n[0];
            Rm[i][j] =
                (i == j ? std::cos(a) : 0) + std::sin(a) * K + (1 - std::cos(a)) * n[i] * n[j];
        }
    auto moved = [&](double x, double y) {
        return Vec3{Rm[0][0] * x + Rm[0][1] * y - x, Rm[1][0] * x + Rm[1][1] * y - y,
                    Rm[2][0] * x + Rm[2][1] * y};
    };
    Vec3 top = moved(0, 8), bottom = moved(0, -8), left = moved(-12, 0);
    char buf[2048];
    std::snprintf(buf, sizeof buf, R"({"pdwcam": 1, "connections": {"default": "fused"},
      "patterns": [
        {"type": "curve", "id": "h", "interpolation": "polyline", "points": [[-12, 0], [8, 0]]},
        {"type": "curve", "id": "v", "interpolation": "polyline", "points": [[0, -8], [0, 8]]}],
      "simulation": {"steps": 24, "max_edge_mm": 0.5, "displace": [
        {"at_mm": [0, 8], "by_mm": [%.17g, %.17g, %.17g]},
        {"at_mm": [0, -8], "by_mm": [%.17g, %.17g, %.17g]},
        {"at_mm": [-12, 0], "by_mm": [%.17g, %.17g, %.17g]}]}})",
                  top.x, top.y, top.z, bottom.x, bottom.y, bottom.z, left.x, left.y, left.z);
    auto d = design::parse_design(buf, "cross.json");
    auto g = design::build_strand_graph(d);
    auto r = simulate(g, *d.simulation, SEC);
    ASSERT_TRUE(r.converged) << r.reason;
    auto naive = simulate(g, *d.simulation, SEC, test::plain_newton());
    EXPECT_FALSE(naive.converged); // stops at an indefinite Hessian early in the turn
    EXPECT_EQ(r.model, "3d");
    const auto& net = *r.network;
    ASSERT_EQ(net.joints().size(), 1u);
    const auto& J = net.joints()[0].rotation;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            EXPECT_NEAR(J[3 * i + j], Rm[i][j], 1e-4) << i << ", " << j;
    // The free end of the horizontal arm, at (8, 0) at rest.
    Vec3 tip = net.vertex_position(net.rods()[0].v.back());
    EXPECT_NEAR(tip.x, Rm[0][0] * 8, 1e-4);
    EXPECT_NEAR(tip.y, Rm[1][0] * 8, 1e-4);
    EXPECT_NEAR(tip.z, Rm[2][0] * 8, 1e-4);
    double elastic = 0;
    for (int t = 0; t < TERM_COUNT; ++t)
        if (t != static_cast<int>(Term::External))
            elastic += r.energy[t];
    EXPECT_LT(elastic, 1e-8);
}

// Everything held: no free DoF is left, in plane or in 3D, and the load steps' tangent is the
// empty system's empty solution (CHOLMOD refuses a system of size 0: this was an internal error
// on a fused squares pattern held whole). A held whole that is moved moves rigidly.
TEST(Robustness, EverythingHeldLeavesNothingToSolve) {
    for (const char* model : {"auto", "3d"})
        for (const char* by : {"", R"(, "by_mm": [1, 0.5])"}) {
            const std::string bc = *by ? "displace" : "fix";
            const std::string json =
                std::string(R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": 3,
      "columns": 3, "pitch_mm": 4, "connections": {"default": "fused"}}],
      "simulation": {"steps": 2, "model": ")") +
                model + R"(", ")" + bc +
                R"(": [{"region": {"min_mm": [-100, -100], "max_mm": [100, 100]})" + by + "}]}}";
            auto d = design::parse_design(json, "held.json");
            auto g = design::build_strand_graph(d);
            auto r = simulate(g, *d.simulation, SEC);
            ASSERT_TRUE(r.converged) << model << " " << bc << ": " << r.reason;
            EXPECT_EQ(r.free_dofs, 0u) << model << " " << bc;
            EXPECT_NEAR(r.max_displacement_mm, *by ? std::hypot(1.0, 0.5) : 0.0, 1e-12);
            double elastic = 0;
            for (int t = 0; t < TERM_COUNT; ++t)
                if (t != static_cast<int>(Term::External))
                    elastic += r.energy[t];
            EXPECT_LT(std::abs(elastic), 1e-12) << model << " " << bc;
        }
}

} // namespace
} // namespace pdw::sim

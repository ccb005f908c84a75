// Homogenisation against analytic results and the paper's qualitative findings; periodicity.
#include "core/error.hpp"
#include "sim/homogenize.hpp"
#include "sim/network.hpp"
#include "sim/report.hpp"
#include "sim_fixtures.hpp"
#include "support/examples.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace pdw::sim {
namespace {

const Section SEC{};

design::Design design_of(const std::string& json) {
    return design::parse_design(json, "cell.json");
}
std::string grid_json(const std::string& connections, int n = 4, double pitch = 4) {
    return R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": )" +
           std::to_string(n) + R"(, "columns": )" + std::to_string(n) + R"(, "pitch_mm": )" +
           std::to_string(pitch) + R"(, "connections": )" + connections + "}]}";
}
const std::string FUSED = R"({"default": "fused"})";
const std::string SLIDING = R"({"default": "sliding", "slider": "vertical"})";

HomogenizationResult run(const design::Design& d, int directions = 8, double strain = 0,
                         int tiles = 1, double h = 0.25, int min_edges_per_link = 2) {
    HomogenizationOptions o;
    o.directions = directions;
    o.strain = strain;
    o.tiles = tiles;
    o.max_edge_mm = h;
    o.min_edges_per_link = min_edges_per_link;
    return homogenize(d, SEC, o);
}
using test::at;

// A grid of 0.5 mm PLA strands at 4 mm pitch: along the strands E = EA / pitch = 171.8 N/mm
// within 0.5 %, fused and sliding alike (the paper: connections do not matter along strands).
TEST(Homogenize, GridAlongStrandsIsAxialStiffnessOverPitch) {
    const double expected = SEC.ea() / 4;
    EXPECT_NEAR(expected, 171.8, 0.05);
    for (const auto& c : {FUSED, SLIDING}) {
        auto r = run(design_of(grid_json(c)));
        ASSERT_TRUE(r.converged) << r.reason;
        EXPECT_NEAR(at(r, 0), expected, 0.005 * expected) << c;
        EXPECT_NEAR(at(r, 90), expected, 0.005 * expected) << c;
        EXPECT_EQ(r.cell.description(), "1 x 1 grid cell, 4 x 4 mm");
    }
}

// Sliding grid at 45 degrees: a mechanism (E ~ 0, flagged). Fused grid at 45 degrees resists
// by bending: rigid-jointed square lattice, E(45) = 2 (EA/l) k / (1 + k) with
// k = 12 EI / (EA l^2), nu(45) = (1 - k) / (1 + k); within 1 % at 0.25 mm edges, converging at
// second order.
TEST(Homogenize, GridAt45DegreesMechanismAndBeamTheory) {
    auto s = run(design_of(grid_json(SLIDING)));
    EXPECT_LT(at(s, 45), 1e-3 * at(s, 0));
    EXPECT_NE(std::find(s.mechanisms_deg.begin(), s.mechanisms_deg.end(), 45.0),
              s.mechanisms_deg.end());

    const double EA = SEC.ea(), EI = SEC.youngs_modulus_mpa * SEC.i_in_plane(), l = 4;
    const double k = 12 * EI / (EA * l * l);
    const double e45 = 2 * (EA / l) * k / (1 + k), nu45 = (1 - k) / (1 + k);
    double prev = 1e9;
    for (double h : {0.5, 0.25, 0.125}) {
        auto f = run(design_of(grid_json(FUSED)), 8, 0, 1, h);
        double err = std::abs(at(f, 45) - e45) / e45;
        EXPECT_LT(err, prev / 3) << "h = " << h;
        prev = err;
        if (h == 0.25) {
            EXPECT_LT(err, 0.01) << at(f, 45) << " vs " << e45;
            EXPECT_NEAR(f.samples[2].nu, nu45, 0.01 * nu45);
        }
    }
}

// The same material from a 1 x 1, 2 x 2 and 4 x 4 tiling of the cell (1e-6 relative).
TEST(Homogenize, TilingsGiveTheSameMaterial) {
    for (const char* name : {"fig4-cell-two-fused-diagonal.json", "squares-type3.json"}) {
        auto d = pdw::test::load_example(name);
        auto one = run(d, 6, 0, 1, 0.5);
        for (int tiles : {2, 4}) {
            if (tiles == 4 && std::string(name) == "squares-type3.json")
                continue; // 4 x 4 squares: covered by the grid, keeps the suite fast
            auto many = run(d, 6, 0, tiles, 0.5);
            for (std::size_t i = 0; i < one.samples.size(); ++i) {
                EXPECT_NEAR(many.samples[i].e_n_per_mm, one.samples[i].e_n_per_mm,
                            1e-6 * one.e_max() + 1e-9)
                    << name << " tiles " << tiles << " theta " << one.samples[i].theta_deg;
                EXPECT_NEAR(many.samples[i].nu, one.samples[i].nu, 1e-5) << name;
            }
        }
    }
}

// The tangent is the same whichever linear solver condenses it (1e-6 of the largest E).
TEST(Homogenize, EveryLinearSolverGivesTheSameTangent) {
    auto d = pdw::test::load_example("fig4-cell-two-fused-diagonal.json");
    HomogenizationOptions o;
    o.directions = 12;
    o.max_edge_mm = 0.5;
    o.min_edges_per_link = 4;
    auto ref = homogenize(d, SEC, o);
    ASSERT_TRUE(ref.converged) << ref.reason;
    for (auto kind : {LinearSolverKind::CholmodSupernodal, LinearSolverKind::EigenLdlt,
                      LinearSolverKind::ConjugateGradient}) {
        o.newton.linear_solver = kind;
        auto r = homogenize(d, SEC, o);
        ASSERT_TRUE(r.converged) << linear_solver_name(kind) << ": " << r.reason;
        ASSERT_EQ(r.samples.size(), ref.samples.size());
        for (std::size_t i = 0; i < r.samples.size(); ++i)
            EXPECT_NEAR(r.samples[i].e_n_per_mm, ref.samples[i].e_n_per_mm, 1e-6 * ref.e_max())
                << linear_solver_name(kind) << " at " << r.samples[i].theta_deg;
    }
}

TEST(Homogenize, SmallestCellOfTheAssignment) {
    std::string why;
    auto c1 = find_unit_cell(
        design_of(grid_json(R"({"cell": {"types": [["F", "F"], ["F", "F"]]}})")), &why);
    ASSERT_TRUE(c1);
    EXPECT_EQ(c1->columns, 1);
    EXPECT_EQ(c1->rows, 1);
    auto c2 = find_unit_cell(
        design_of(grid_json(R"({"cell": {"types": [["F", "S"], ["F", "S"]]}})")), &why);
    ASSERT_TRUE(c2);
    EXPECT_EQ(c2->columns, 2);
    EXPECT_EQ(c2->rows, 1);
    EXPECT_FALSE(find_unit_cell(pdw::test::load_example("actuation.json"), &why));
    EXPECT_NE(why.find("3 patterns"), std::string::npos) << why;
    try {
        run(pdw::test::load_example("actuation.json"));
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not periodic"), std::string::npos) << e.what();
    }
}

// The periodic models are stress free at rest (the images and the rest curves agree) and their
// derivatives, macro strain included, match finite differences.
TEST(Homogenize, PeriodicModelsAtRestAndDerivatives) {
    for (const char* name :
         {"fig4-cell-two-fused-diagonal.json", "squares-type4.json", "circles-sliding.json"}) {
        auto d = pdw::test::load_example(name);
        std::string why;
        auto cell = find_unit_cell(d, &why);
        ASSERT_TRUE(cell) << why;
        ModelOptions mo;
        mo.max_edge_mm = 1.0;
        auto pm = build_periodic_model(d, *cell, SEC, mo);
        RodNetwork& net = *pm.network;
        EXPECT_NEAR(net.energy_full(net.state()), 0, 1e-10) << name;
        auto g = net.gradient_full(net.state());
        double mx = 0;
        for (double v : g)
            mx = std::max(mx, std::abs(v));
        EXPECT_LT(mx, 1e-7) << name;
        if (std::string(name) == "fig4-cell-two-fused-diagonal.json") {
            net.set_macro_direction(0.3);
            test::randomize(net, 5, 1.0);
            for (int t = 0; t < TERM_COUNT; ++t)
                test::check_derivatives(net, 1u << t, to_string(static_cast<Term>(t)));
        }
    }
}

bool symmetric_about_axes(const HomogenizationResult& r, double tol) {
    // samples at k * 180 / n: E(theta) == E(180 - theta)
    std::size_t n = r.samples.size();
    for (std::size_t k = 1; k < n; ++k)
        if (std::abs(r.samples[k].e_n_per_mm - r.samples[n - k].e_n_per_mm) > tol * r.e_max())
            return false;
    return true;
}
bool symmetric_about_diagonal(const HomogenizationResult& r, double tol) {
    // E(45 + x) == E(45 - x): with n divisible by 4, sample 45 is n/4
    std::size_t n = r.samples.size(), q = n / 4;
    for (std::size_t k = 1; k < q; ++k)
        if (std::abs(r.samples[q + k].e_n_per_mm - r.samples[q - k].e_n_per_mm) > tol * r.e_max())
            return false;
    return true;
}

// The paper's qualitative results (Figs. 6 and 8) as numbers, at small strain.
TEST(Homogenize, SquaresAndCirclesQualitativeResults) {
    auto t1 = run(pdw::test::load_example("squares-type1.json"), 40);
    auto t2 = run(pdw::test::load_example("squares-type2.json"), 40);
    auto t3 = run(pdw::test::load_example("squares-type3.json"), 40);
    auto t4 = run(pdw::test::load_example("squares-type4.json"), 40);
    // Type 1 (all fused): the stiffest, and quasi-isotropic (max/min below 2.5).
    EXPECT_LT(t1.e_max() / t1.e_min(), 2.5);
    EXPECT_GT(t1.e_min(), t3.e_max());
    EXPECT_GT(t1.e_min(), t4.e_max());
    // Type 2 (every channel sliding horizontally): zero horizontal stiffness.
    EXPECT_LT(at(t2, 0), 1e-3 * t2.e_max());
    EXPECT_GT(at(t2, 90), 0.5 * t1.e_min());
    // Type 3: orthotropic (mirror symmetric about the lattice axes), clearly anisotropic.
    EXPECT_TRUE(symmetric_about_axes(t3, 1e-6));
    EXPECT_GT(t3.e_max() / t3.e_min(), 1.5);
    // Type 4 (Type 3 with one corner fused): the symmetry is broken.
    EXPECT_FALSE(symmetric_about_axes(t4, 1e-3));

    auto cf = run(pdw::test::load_example("circles-fused.json"), 40);
    auto cs = run(pdw::test::load_example("circles-sliding.json"), 40);
    // All fused: orthotropic. All sliding: softer and asymmetric about the diagonal (the
    // channels are asymmetric).
    EXPECT_TRUE(symmetric_about_axes(cf, 1e-6));
    EXPECT_TRUE(symmetric_about_diagonal(cf, 1e-6));
    EXPECT_FALSE(symmetric_about_axes(cs, 1e-3));
    EXPECT_LT(cs.e_max(), cf.e_max());
}

// Finite strain: at 0.01 % strain the secant modulus equals the tangent (1e-3 relative), and
// the grid along its strands stays EA / pitch at 10 %.
TEST(Homogenize, FiniteStrainMatchesTangentAndGridAxial) {
    auto d = design_of(grid_json(FUSED));
    auto tangent = run(d, 4);
    auto tiny = run(d, 4, 1e-4);
    ASSERT_TRUE(tiny.converged) << tiny.reason;
    for (std::size_t i = 0; i < tangent.samples.size(); ++i)
        EXPECT_NEAR(tiny.samples[i].e_n_per_mm, tangent.samples[i].e_n_per_mm,
                    1e-3 * tangent.samples[i].e_n_per_mm);
    auto ten = run(d, 4, 0.1);
    ASSERT_TRUE(ten.converged) << ten.reason;
    EXPECT_NEAR(at(ten, 0), SEC.ea() / 4, 0.005 * SEC.ea() / 4);
    EXPECT_GT(at(ten, 45), at(tangent, 45)); // stiffening as the strands align
}

// Squares Type 2 at finite strain: horizontally a mechanism at 10 %, stiffening once the
// sliding limits engage. With the limit at the strand width (0.5 mm, the default) the channels
// have 3.1 mm of travel per crossing, ~37 % strain per cell; with the limit at the channel's
// half base (1.2 mm) they run out at ~29 %, so at 30 % E(0) is finite (> 50x its 10 % value).
TEST(Homogenize, SquaresType2StiffensWhenTheSlidingLimitsEngage) {
    auto d = pdw::test::load_example("squares-type2.json");
    auto at_strain = [&](double strain) {
        HomogenizationOptions o;
        o.strain = strain;
        o.thetas_deg = {0};
        o.model.sliding_gap_mm = 1.2;
        auto r = homogenize(d, SEC, o);
        EXPECT_TRUE(r.converged) << r.reason;
        return r.samples.at(0).e_n_per_mm;
    };
    double e10 = at_strain(0.1), e30 = at_strain(0.3);
    auto tangent = run(d, 4);
    EXPECT_LT(e10, 1e-3 * at(tangent, 90));
    EXPECT_GT(e30, 50 * e10) << "E(0) " << e10 << " at 10 %, " << e30 << " at 30 %";
}

} // namespace
} // namespace pdw::sim

namespace pdw::sim {
namespace {

HomogenizationResult at_strain(const design::Design& d, double strain,
                               const std::vector<double>& thetas,
                               design::SimModel model = design::SimModel::Auto) {
    HomogenizationOptions o;
    o.strain = strain;
    o.thetas_deg = thetas;
    o.min_edges_per_link = 2;
    o.max_edge_mm = 0.5;
    o.model_kind = model;
    return homogenize(d, SEC, o);
}

// Same answer whatever the sweep: directions further apart than the anchor spacing are each
// loaded from rest, so a direction's E and nu do not depend on which directions were solved
// before it (a warm start from the neighbour gave the fused grid at -10 % E(135) = 36.85 with
// nu = -14.2 instead of E(45)).
TEST(Homogenize, SweepEqualsEachDirectionFromRest) {
    struct Case {
        const char* example;
        double strain;
    };
    for (Case c : {Case{"grid-fused-20x20.json", -0.1}, Case{"grid-fused-20x20.json", 0.1},
                   Case{"fig4-cell-two-fused-diagonal.json", 0.1},
                   Case{"fig4-cell-one-fused.json", -0.05}}) {
        auto d = pdw::test::load_example(c.example);
        const std::vector<double> thetas = {0, 30, 45, 85.5, 135};
        auto sweep = at_strain(d, c.strain, thetas);
        ASSERT_EQ(sweep.samples.size(), thetas.size());
        for (std::size_t k = 0; k < thetas.size(); ++k) {
            auto alone = at_strain(d, c.strain, {thetas[k]});
            const auto& a = sweep.samples[k];
            const auto& b = alone.samples.at(0);
            ASSERT_EQ(a.converged, b.converged) << c.example << " " << thetas[k];
            if (!a.converged)
                continue;
            EXPECT_NEAR(a.e_n_per_mm, b.e_n_per_mm, 1e-7 * std::max(1.0, b.e_n_per_mm))
                << c.example << " at " << c.strain << ", " << thetas[k] << " deg";
            EXPECT_NEAR(a.nu, b.nu, 1e-6) << c.example << " " << thetas[k];
        }
        // The fused grid is symmetric about 90 degrees: E(135) = E(45) from rest.
        if (std::string(c.example) == "grid-fused-20x20.json") {
            EXPECT_NEAR(at(sweep, 135), at(sweep, 45), 1e-6 * at(sweep, 45));
        }
    }
}

// Continuation between directions loaded from rest changes the cost, not the answer, where the
// from-rest answer jumps between branches:
// - the Fig. 4 cell with a diagonal pair fused, between 27 and 36 deg: loaded from rest, its
//   sliding limits put it on another branch from 29.7 deg on (0.25 % softer); the chain from
//   27 deg lags on the branch it came from up to 31.5 deg and only then falls onto the other
//   (a jump: it is not smooth, so the chain back from 36 deg is solved too), so the two chains
//   disagree there and those directions are loaded from rest;
// - squares Type 3 from 0 to 7.2 deg: loaded from rest along 0 deg the squares do not turn
//   (the symmetric state its neighbours leave, 0.4199 N/mm against 0.4170 at 0.9 deg), so the
//   chain from 0 deg ends on another branch than 7.2 deg's own and the arc is split.
// Every direction equals the one loaded from rest, and some directions are continued and some
// between loaded from rest (squares Type 3 with fewer Newton iterations).
TEST(Homogenize, ContinuedDirectionsEqualThoseLoadedFromRest) {
    struct Case {
        const char* example;
        double from_deg;
        int directions;
        double spacing_deg;
        bool cheaper; ///< fewer iterations (not so on the Fig. 4 cell: its fold costs ~85 each)
    };
    for (Case c : {Case{"fig4-cell-two-fused-diagonal.json", 27, 11, 9.5, false},
                   Case{"squares-type3.json", 0, 9, 8, true}}) {
        SCOPED_TRACE(c.example);
        auto d = pdw::test::load_example(c.example);
        HomogenizationOptions o;
        o.strain = 0.1;
        for (int k = 0; k < c.directions; ++k)
            o.thetas_deg.push_back(c.from_deg + 0.9 * k);
        o.anchor_spacing_deg = 0;
        const auto rest = homogenize(d, SEC, o);
        o.anchor_spacing_deg = c.spacing_deg;
        const auto cont = homogenize(d, SEC, o);
        EXPECT_EQ(rest.rest_directions, c.directions);
        ASSERT_EQ(cont.samples.size(), rest.samples.size());
        int continued = 0;
        for (std::size_t k = 0; k < rest.samples.size(); ++k) {
            const auto &x = rest.samples[k], &y = cont.samples[k];
            SCOPED_TRACE(x.theta_deg);
            ASSERT_TRUE(x.converged && y.converged);
            EXPECT_NEAR(y.e_n_per_mm, x.e_n_per_mm, 1e-6 * std::max(1.0, x.e_n_per_mm));
            EXPECT_NEAR(y.nu, x.nu, 1e-6 * std::max(1.0, std::abs(x.nu)));
            EXPECT_NEAR(y.shear, x.shear, 1e-6 * std::max(1.0, std::abs(x.shear)));
            EXPECT_EQ(y.limits_engaged, x.limits_engaged);
            if (y.continued_from_deg >= 0) {
                ++continued;
                EXPECT_EQ(y.load_steps, 1);
                EXPECT_NEAR(y.continued_from_deg, x.theta_deg - 0.9, 1e-9);
                EXPECT_NEAR(y.anchors_deg[0], c.from_deg, 10);
                EXPECT_LT(y.anchors_deg[0], x.theta_deg);
                EXPECT_GT(y.anchors_deg[1], x.theta_deg);
            }
        }
        EXPECT_EQ(continued, c.directions - cont.rest_directions);
        EXPECT_GE(continued, 2);
        // Besides the two ends: the fold's directions, or the split's.
        EXPECT_GE(cont.rest_directions, 3);
        if (c.cheaper) {
            EXPECT_LT(cont.iterations, rest.iterations);
        }
    }
}

// A direction whose load from rest fails is continued at the full strain from its nearest
// neighbour in planar equilibrium, and named. The failures are injected (a run's first
// direction: only the chain back from its neighbour reaches it; a block of two; a run's last),
// on a cell with one branch (fused circles), where the continued values equal those loaded
// from rest; with and without the continuation between anchors. A direction whose
// neighbours buckled out of plane (the Fig. 4 one-fused cell at 10 %) has no planar state to
// continue from and stays failed.
TEST(Homogenize, DirectionsWhoseLoadFromRestFailsAreContinuedFromANeighbour) {
    auto d = pdw::test::load_example("circles-fused.json");
    HomogenizationOptions o;
    o.strain = 0.1;
    o.use_symmetry = false;
    for (int k = 0; k < 10; ++k)
        o.thetas_deg.push_back(0.9 * k);
    o.anchor_spacing_deg = 0;
    const auto reference = homogenize(d, SEC, o);
    ASSERT_TRUE(reference.converged) << reference.reason;
    const std::vector<double> failing = {0, 0.9 * 3, 0.9 * 4, 0.9 * 9};
    const std::vector<double> from = {0.9, 0.9 * 2, 0.9 * 3, 0.9 * 8};
    o.fail_from_rest_deg = failing;
    for (double spacing : {0.0, 18.0}) {
        SCOPED_TRACE(spacing);
        o.anchor_spacing_deg = spacing;
        o.continue_failed = false;
        const auto bare = homogenize(d, SEC, o);
        EXPECT_FALSE(bare.converged);
        EXPECT_EQ(bare.converged_count(), 6);
        EXPECT_EQ(bare.rescued_directions, 0);
        o.continue_failed = true;
        const auto res = homogenize(d, SEC, o);
        ASSERT_TRUE(res.converged) << res.reason;
        EXPECT_EQ(res.rescued_directions, 4);
        // The outputs name them: the summary counts them, the JSON says why and from where.
        EXPECT_NE(homogenization_summary(res).find(
                      "4 whose load from rest failed continued from a converged neighbour"),
                  std::string::npos)
            << homogenization_summary(res);
        const auto json = nlohmann::json::parse(homogenization_json(res, "circles-fused"));
        EXPECT_EQ(json["load_path"]["rescued_directions"], 4);
        int named = 0;
        for (const auto& smp : json["samples"])
            if (smp.contains("from_rest_failure")) {
                ++named;
                EXPECT_EQ(smp["from_rest_failure"], "refused (fault injection)");
                EXPECT_TRUE(smp.contains("continued_from_theta_deg"));
                EXPECT_FALSE(smp.contains("anchors_theta_deg"));
            }
        EXPECT_EQ(named, 4);
        for (std::size_t k = 0; k < res.samples.size(); ++k) {
            const auto &x = reference.samples[k], &y = res.samples[k];
            SCOPED_TRACE(x.theta_deg);
            EXPECT_NEAR(y.e_n_per_mm, x.e_n_per_mm, 1e-6 * x.e_n_per_mm);
            EXPECT_NEAR(y.nu, x.nu, 1e-6 * std::max(1.0, std::abs(x.nu)));
            EXPECT_NEAR(y.shear, x.shear, 1e-6 * std::max(1.0, std::abs(x.shear)));
            const auto f = std::find_if(failing.begin(), failing.end(),
                                        [&](double t) { return std::abs(t - x.theta_deg) < 1e-9; });
            if (f == failing.end()) {
                EXPECT_TRUE(y.from_rest_failure.empty());
                continue;
            }
            EXPECT_EQ(y.from_rest_failure, "refused (fault injection)");
            EXPECT_NEAR(y.continued_from_deg, from[static_cast<std::size_t>(f - failing.begin())],
                        1e-9);
            EXPECT_EQ(y.load_steps, 1);
            EXPECT_EQ(y.anchors_deg[0], -1);
        }
    }

    auto fig4 = pdw::test::load_example("fig4-cell-one-fused.json");
    HomogenizationOptions b;
    b.strain = 0.1;
    b.use_symmetry = false;
    b.thetas_deg = {9, 9.9, 10.8};
    b.fail_from_rest_deg = {9.9};
    const auto buckled = homogenize(fig4, SEC, b);
    ASSERT_EQ(buckled.samples.size(), 3u);
    EXPECT_EQ(buckled.samples[0].model, "3d");
    EXPECT_EQ(buckled.samples[2].model, "3d");
    EXPECT_FALSE(buckled.samples[1].converged);
    EXPECT_EQ(buckled.rescued_directions, 0);
}

// The strain path's predictors (secant, and the tangent for the first step) change the cost,
// not the answer: the same E and nu from rest as steps started from the last state moved
// affinely, on a fused cell that buckles in places (Fig. 4), a sliding one and the sliding
// squares' mechanisms, with fewer Newton iterations in all.
TEST(Homogenize, StrainPathPredictorsChangeTheCostNotTheAnswer) {
    for (const char* example :
         {"fig4-cell-one-fused.json", "circles-sliding.json", "squares-type3.json"}) {
        auto d = pdw::test::load_example(example);
        HomogenizationOptions o;
        o.strain = 0.1;
        o.thetas_deg = {0, 30, 60, 90, 135};
        o.lattice_directions = false;
        auto with = homogenize(d, SEC, o);
        o.path_predictors = false;
        auto without = homogenize(d, SEC, o);
        ASSERT_EQ(with.samples.size(), without.samples.size());
        long it_with = 0, it_without = 0;
        for (std::size_t k = 0; k < with.samples.size(); ++k) {
            const auto& a = with.samples[k];
            const auto& b = without.samples[k];
            ASSERT_TRUE(a.converged && b.converged) << example << " " << a.theta_deg;
            EXPECT_NEAR(a.e_n_per_mm, b.e_n_per_mm, 1e-5 * std::max(1.0, b.e_n_per_mm))
                << example << " " << a.theta_deg;
            EXPECT_NEAR(a.nu, b.nu, 1e-4) << example << " " << a.theta_deg;
            it_with += a.iterations;
            it_without += b.iterations;
        }
        EXPECT_LT(it_with, it_without) << example;
    }
}

// Compressed along its strands the fused grid's planar equilibrium is unstable out of plane
// (the struts buckle): the 3D check finds it and the 3D state is far softer than the planar
// one; in tension along the diagonal the planar state is stable and stays planar.
TEST(Homogenize, CompressionBucklesOutOfPlaneTensionStaysPlanar) {
    auto d = pdw::test::load_example("grid-fused-20x20.json");
    auto c = at_strain(d, -0.05, {0});
    ASSERT_TRUE(c.converged) << c.reason;
    const auto& s = c.samples.at(0);
    EXPECT_EQ(s.model, "3d");
    EXPECT_GE(s.mode_cells, 1);
    EXPECT_LT(s.e_n_per_mm, 0.75 * s.e_planar) << s.e_n_per_mm << " vs planar " << s.e_planar;
    auto planar = at_strain(d, -0.05, {0}, design::SimModel::Planar);
    EXPECT_NEAR(planar.samples.at(0).e_n_per_mm, s.e_planar, 1e-6 * s.e_planar);
    auto t = at_strain(d, 0.1, {45});
    ASSERT_TRUE(t.converged) << t.reason;
    EXPECT_EQ(t.samples.at(0).model, "planar") << t.model_reason;
}

// Sampling cannot miss a peak: a sliding grid rotated by 30 degrees is stiff only along its
// strands (EA / pitch at 30 and 120 degrees), which 200 fixed directions at 0.9 degree steps
// do not contain.
TEST(Homogenize, RotatedSlidingGridPeaksAreSampled) {
    auto d = design_of(R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": 4,
      "columns": 4, "pitch_mm": 4, "rotation_deg": 30,
      "connections": {"default": "sliding", "slider": "vertical"}}]})");
    HomogenizationOptions o;
    auto r = homogenize(d, SEC, o);
    ASSERT_TRUE(r.converged) << r.reason;
    EXPECT_NEAR(r.e_max(), SEC.ea() / 4, 0.01 * SEC.ea() / 4);
    EXPECT_NEAR(std::fmod(r.theta_of_e_max(), 90.0), 30.0, 1e-6);
    o.lattice_directions = false;
    auto fixed = homogenize(d, SEC, o);
    EXPECT_LT(fixed.e_max(), 0.5 * r.e_max()); // what the fixed sampling reported
}

// The promised accuracy at every pitch: at least 16 edges per link, so the fused grid's 45-degree
// modulus is within 1 % of beam theory at 3 mm as at 4 mm pitch (absolute 0.25 mm edges gave
// 1.35 % at 3 mm).
TEST(Homogenize, ResolutionPerLinkHoldsAtEveryPitch) {
    for (double pitch : {2.0, 3.0, 4.0, 8.0}) {
        auto d = design_of(grid_json(FUSED, 4, pitch));
        HomogenizationOptions o;
        o.thetas_deg = {45};
        auto r = homogenize(d, SEC, o);
        const double EA = SEC.ea(), EI = SEC.youngs_modulus_mpa * SEC.i_in_plane();
        const double k = 12 * EI / (EA * pitch * pitch);
        const double e45 = 2 * (EA / pitch) * k / (1 + k);
        EXPECT_NEAR(r.samples.at(0).e_n_per_mm, e45, 0.01 * e45) << "pitch " << pitch;
    }
}

} // namespace
} // namespace pdw::sim

namespace pdw::sim {
namespace {

// An inverted cell is a failed direction, never a sample: the sliding grid compressed by 50 %
// along its strands collapses (det F -> 0) and the direction fails with that reason; when no
// direction converged the summary prints no figures.
TEST(Homogenize, InvertedCellIsAFailedDirectionAndNoFiguresWithoutResults) {
    auto d = pdw::test::load_example("grid-sliding-20x20.json");
    HomogenizationOptions o;
    o.strain = -0.5;
    o.thetas_deg = {0};
    auto r = homogenize(d, SEC, o);
    ASSERT_EQ(r.samples.size(), 1u);
    EXPECT_FALSE(r.samples[0].converged);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.samples[0].reason.find("inside out"), std::string::npos) << r.samples[0].reason;
    const std::string summary = homogenization_summary(r);
    EXPECT_NE(summary.find("no direction converged"), std::string::npos) << summary;
    EXPECT_EQ(summary.find("E min"), std::string::npos) << summary;
    EXPECT_EQ(summary.find("nan"), std::string::npos) << summary;
    EXPECT_EQ(summary.find("1e+300"), std::string::npos) << summary;
}

} // namespace
} // namespace pdw::sim

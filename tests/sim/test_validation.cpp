// Physics against analytic results, with the tolerances stated per test.
#include "core/error.hpp"
#include "sim/network.hpp"
#include "sim/newton.hpp"
#include "sim/simulate.hpp"
#include "sim/validate.hpp"
#include "sim_fixtures.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace pdw::sim {
namespace {

const Section SEC{}; // PLA, 0.5 mm round
const double EI = SEC.youngs_modulus_mpa * SEC.i_in_plane();
const double EA = SEC.ea();

std::string fmt(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

// A straight strand from (-h/2, 0) to (L, 0), held in the region x <= 0: the clamp acts at the
// region's boundary, the support (x = 0), exactly (ModelOptions::hold_regions); tip force
// (fx, fy).
SimulationResult cantilever(double L, int N, double fx, double fy, int steps) {
    double h = L / (N + 0.5);
    std::string json = R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "beam",
      "interpolation": "polyline", "points": [[)" +
                       fmt(-h / 2) + R"(, 0], [)" + fmt(L) + R"(, 0]]}],
      "simulation": {"max_edge_mm": )" +
                       fmt(h * 1.000001) + R"(, "steps": )" + std::to_string(steps) + R"(,
        "fix": [{"region": {"min_mm": [)" +
                       fmt(-h) + R"(, -1], "max_mm": [0, 1]}}],
        "forces": [{"at_mm": [)" +
                       fmt(L) + R"(, 0], "force_N": [)" + fmt(fx) + ", " + fmt(fy) + R"(]}]}})";
    design::Design d = design::parse_design(json, "beam.json");
    auto g = design::build_strand_graph(d);
    return simulate(g, *d.simulation, SEC);
}

Vec3 tip(const SimulationResult& r) {
    const auto& rod = r.network->rods()[0];
    return r.network->vertex_position(rod.v.back());
}

// Small deflection: PL^3 / 3EI within 0.1 % at N = 80 edges, and second-order convergence
// (the error falls by more than 3x per halving of the edge length).
TEST(Validation, CantileverSmallDeflectionConverges) {
    const double L = 20, P = 1e-4;
    const double exact = P * L * L * L / (3 * EI);
    double prev_err = 1e9;
    for (int N : {10, 20, 40, 80}) {
        auto r = cantilever(L, N, 0, P, 1);
        ASSERT_TRUE(r.converged) << r.reason;
        EXPECT_EQ(r.model, "planar");
        double err = std::abs(tip(r).y - exact) / exact;
        EXPECT_LT(err, prev_err / 3) << "N = " << N << ": error " << err;
        prev_err = err;
        if (N == 80) {
            EXPECT_LT(err, 0.001) << "tip " << tip(r).y << " vs " << exact;
        }
    }
}

// Large deflection against the tabulated elastica (alpha = PL^2/EI): within 0.5 %.
TEST(Validation, CantileverElastica) {
    const double L = 20;
    for (auto [alpha, ratio] : {std::pair{2.0, 0.49346}, std::pair{10.0, 0.81061}}) {
        auto r = cantilever(L, 80, 0, alpha * EI / (L * L), 20);
        ASSERT_TRUE(r.converged) << r.reason;
        EXPECT_NEAR(tip(r).y / L, ratio, 0.005 * ratio) << "alpha " << alpha;
    }
}

// Axial stretch: FL/EA (the stretching energy is exact for a straight rod): 1e-6 relative.
TEST(Validation, AxialStretch) {
    const double L = 20, F = 5;
    auto r = cantilever(L, 40, F, 0, 1);
    ASSERT_TRUE(r.converged) << r.reason;
    double free_length = L; // from the held region's boundary, the support
    EXPECT_NEAR(tip(r).x - L, F * free_length / EA, 1e-6 * F * L / EA);
    EXPECT_NEAR(r.reactions.at(0).force_n.x, -F, 1e-6 * F);
}

// Pure twist: torque T = GJ phi / L_eff, L_eff the distance between the held edges' midpoints;
// 1e-6 relative (the twist energy is quadratic in the twist angles).
TEST(Validation, PureTwist) {
    const double L = 20, h = 0.5, phi = 0.3;
    auto g = test::graph_of(R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "bar",
      "interpolation": "polyline", "points": [[0, 0], [20, 0]]}]})");
    ModelOptions mo;
    mo.max_edge_mm = h;
    auto net = build_patch_model(g, SEC, mo);
    std::vector<char> free(net->dof_count(), 0);
    int edges = static_cast<int>(net->edge_count());
    for (int e = 1; e + 1 < edges; ++e)
        free[net->dof_twist(e)] = 1;
    net->state()[net->dof_twist(edges - 1)] = phi;
    net->set_free(free);
    auto rep = solve_equilibrium(*net);
    ASSERT_TRUE(rep.converged) << rep.reason;
    auto grad = net->gradient_full(net->state());
    double GJ = SEC.youngs_modulus_mpa / (2 * (1 + SEC.poisson)) * SEC.torsion_j();
    double l_eff = L - h;
    EXPECT_NEAR(grad[net->dof_twist(edges - 1)], GJ * phi / l_eff, 1e-6 * GJ * phi / l_eff);
}

const char* RING = R"({"pdwcam": 1, "patterns": [{"type": "circles", "id": "ring", "rows": 1,
  "columns": 1, "radius_mm": 10}], "simulation": {"max_edge_mm": 0.4909, "steps": 1, %s}})";

std::string ring_json(const std::string& body) {
    char buf[2048];
    std::snprintf(buf, sizeof buf, RING, body.c_str());
    return buf;
}

// A naturally curved ring stays at rest with zero load: no spurious forces from the rest shape.
TEST(Validation, RingAtRest) {
    auto d = design::parse_design(ring_json(R"("fix": [{"at_mm": [0, -10]}])"), "ring.json");
    auto g = design::build_strand_graph(d);
    auto r = simulate(g, *d.simulation, SEC);
    ASSERT_TRUE(r.converged) << r.reason;
    EXPECT_LT(r.max_displacement_mm, 1e-9);
    EXPECT_EQ(r.steps.at(0).newton.iterations, 0);
}

// Ring under diametral loads P at `edges` edges: the loaded diameter's shortening and the other
// diameter's growth, in units of P R^3 / EI, and the Newton report.
struct RingResult {
    double shorten = 0, grow = 0;
    NewtonReport rep;
};
RingResult ring_diametral(int edges) {
    const double R = 10, P = 1e-3;
    const double h = 2 * PI * R / edges * 1.0001;
    auto d =
        design::parse_design(ring_json(R"("forces": [{"at_mm": [0, 10], "force_N": [0, -0.001]},
                               {"at_mm": [0, -10], "force_N": [0, 0.001]}],
                    "fix": [{"at_mm": [10, 0], "rotations": false},
                            {"at_mm": [-10, 0], "rotations": false}])"),
                             "ring.json");
    // Hold only what removes rigid motion: fixing the side points fully would over-constrain,
    // so the test frees their x again below through a custom mask.
    auto g = design::build_strand_graph(d);
    ModelOptions mo;
    mo.max_edge_mm = h;
    auto net = build_patch_model(g, SEC, mo);
    auto nearest = [&](double x, double y) {
        int best = -1;
        double bd = 1e9;
        for (std::size_t i = 0; i < net->nodes().size(); ++i) {
            double dd = std::hypot(net->nodes()[i].rest.x - x, net->nodes()[i].rest.y - y);
            if (dd < bd) {
                bd = dd;
                best = static_cast<int>(i);
            }
        }
        EXPECT_LT(bd, 1e-6);
        return best;
    };
    int top = nearest(0, R), bottom = nearest(0, -R), right = nearest(R, 0), left = nearest(-R, 0);
    std::vector<char> free(net->dof_count(), 1);
    for (std::size_t i = 0; i < free.size(); ++i)
        if (net->kind(i) == DofKind::Z || net->kind(i) == DofKind::Twist)
            free[i] = 0;
    free[3 * top] = free[3 * bottom] = 0;         // x of the loaded points: no rotation/x drift
    free[3 * right + 1] = free[3 * left + 1] = 0; // y of the side points: no y drift
    net->set_free(free);
    net->loads()[3 * top + 1] = -P;
    net->loads()[3 * bottom + 1] = P;
    NewtonOptions no;
    no.force_tolerance_n = 1e-7 * P;
    RingResult out;
    out.rep = solve_equilibrium(*net, no);
    const auto& q = net->state();
    double unit = P * R * R * R / EI;
    out.shorten = ((2 * R) - (q[3 * top + 1] - q[3 * bottom + 1])) / unit;
    out.grow = ((q[3 * right] - q[3 * left]) - 2 * R) / unit;
    return out;
}

// Ring under diametral loads P: the loaded diameter shortens by (pi/4 - 2/pi) = 0.148778
// PR^3/EI, the other grows by (2/pi - 1/2) = 0.136620 PR^3/EI (inextensible theory). With
// stretching (Roark, thin ring, K1 = K2 = 1 - alpha, alpha = I / (A R^2) = 1.6e-4, no shear):
// (1 - alpha) pi/4 - 2 (1 - alpha)^2 / pi and 2 (1 - alpha)^2 / pi - (1 - alpha) / 2. Measured
// within 0.2 % of those at 128 and 2048 edges (the rest shape is a C^2 spline through the
// circle, not the circle); refinement from 128 to 2048 edges changes them by < 0.05 %, and the
// 2048-edge ring converges (an absolute tolerance of old sat below round-off there).
TEST(Validation, RingDiametralLoad) {
    const double alpha = SEC.i_in_plane() / (SEC.area() * 100);
    const double shorten = (1 - alpha) * PI / 4 - 2 * (1 - alpha) * (1 - alpha) / PI;
    const double grow = 2 * (1 - alpha) * (1 - alpha) / PI - (1 - alpha) / 2;
    RingResult coarse = ring_diametral(128), fine = ring_diametral(2048);
    for (const RingResult* r : {&coarse, &fine}) {
        ASSERT_TRUE(r->rep.converged) << r->rep.reason;
        EXPECT_NEAR(r->shorten, shorten, 2e-3 * shorten);
        EXPECT_NEAR(r->grow, grow, 2e-3 * grow);
    }
    EXPECT_NEAR(coarse.shorten, fine.shorten, 5e-4 * shorten);
    EXPECT_NEAR(coarse.grow, fine.grow, 5e-4 * grow);
}

// One horizontal strand through three vertical bars (held at their ends), pulled at its left
// end by a prescribed displacement.
SimulationResult pull(const char* type, double by, double overhang = 3, bool naive = false) {
    std::string json = R"({"pdwcam": 1, "patterns": [
      {"type": "grid", "id": "bars", "rows": 0, "columns": 3, "pitch_mm": 4, "overhang_mm": 6},
      {"type": "curve", "id": "slider", "interpolation": "polyline",
       "points": [[)" + fmt(-4 - overhang) +
                       R"(, 0], [)" + fmt(4 + overhang) + R"(, 0]],
       "connections": {"default": ")" +
                       type + R"(", "slider": "self"}}],
      "simulation": {"steps": 4, "max_edge_mm": 0.5,
        "fix": [{"region": {"min_mm": [-5, -6.1], "max_mm": [5, -5.9]}},
                {"region": {"min_mm": [-5, 5.9], "max_mm": [5, 6.1]}}],
        "displace": [{"at_mm": [)" +
                       fmt(-4 - overhang) + R"(, 0], "by_mm": [)" + fmt(-by) + R"(, 0]}]}})";
    auto d = design::parse_design(json, "pull.json");
    auto g = design::build_strand_graph(d);
    return simulate(g, *d.simulation, SEC, naive ? test::plain_newton() : SimulationOptions{});
}

// How far the crossing nodes moved along the pull (the bars' midpoints).
double max_crossing_shift(const SimulationResult& r) {
    double m = 0;
    const auto& net = *r.network;
    for (std::size_t i = 0; i < net.nodes().size(); ++i)
        if (net.nodes()[i].crossing >= 0)
            m = std::max(m, std::abs(net.state()[3 * i] - net.nodes()[i].rest.x));
    return m;
}

// Sliding: the strand translates through the channels resisted only by the regulariser
// (3 crossings x 1e-4 N/mm x 1 mm = 3e-4 N, within 5 %); fused: the bars bend (Fig. 2, right)
// and the pull needs > 100x more force.
TEST(Validation, PullThroughSlidingVersusFused) {
    auto s = pull("sliding", 1.0);
    ASSERT_TRUE(s.converged) << s.reason;
    double fs = std::abs(s.reactions.back().force_n.x);
    EXPECT_NEAR(fs, 3e-4, 0.05 * 3e-4);
    for (const auto& sl : s.sliding)
        EXPECT_NEAR(sl.amount_mm, 1.0, 0.02);
    auto f = pull("fused", 1.0);
    ASSERT_TRUE(f.converged) << f.reason;
    double ff = std::abs(f.reactions.back().force_n.x);
    EXPECT_GT(ff, 100 * fs);
    // Sliding leaves the bars in place; fused drags the crossings along, bending the bars.
    EXPECT_LT(max_crossing_shift(s), 0.01);
    EXPECT_GT(max_crossing_shift(f), 0.5);
}

// The sliding limit stops the strand when its far end reaches the last channel: with 3 mm of
// overhang and the default 0.5 mm gap the strand slides freely for 2.5 mm, then resists
// strongly.
TEST(Validation, SlidingLimitStopsAtStrandEnd) {
    auto free_pull = pull("sliding", 1.2);
    auto blocked = pull("sliding", 3.5);
    ASSERT_TRUE(free_pull.converged) << free_pull.reason;
    ASSERT_TRUE(blocked.converged) << blocked.reason;
    double f1 = std::abs(free_pull.reactions.back().force_n.x);
    double f2 = std::abs(blocked.reactions.back().force_n.x);
    EXPECT_GT(f2, 100 * f1);
    // The crossing next to the far end (id 3, at x = 4) is held by the limit near
    // 3 - 0.5 mm; the strand then drags its bar along (the others slide on).
    double last = 0;
    for (const auto& sl : blocked.sliding)
        if (sl.crossing_id == 3)
            last = sl.amount_mm;
    // Plain Newton (full steps, one load step each) on the same pull for comparison: the
    // contact switching on is where it breaks down.
    auto naive = pull("sliding", 3.5, 3, true);
    EXPECT_FALSE(naive.converged);
    EXPECT_GT(last, 2.3);
    EXPECT_LT(last, 2.65) << "pull force " << f2 << " N vs free " << f1 << " N";
}

TEST(Validation, SelectorThatSelectsNothingIsAnInputError) {
    std::string json = R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "b",
      "interpolation": "polyline", "points": [[0, 0], [10, 0]]}],
      "simulation": {"fix": [{"region": {"min_mm": [50, 50], "max_mm": [60, 60]}}]}})";
    auto d = design::parse_design(json, "x.json");
    auto g = design::build_strand_graph(d);
    try {
        SimulationOptions so;
        so.file = "x.json";
        simulate(g, *d.simulation, SEC, so);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/simulation/fix/0/region"), std::string::npos)
            << e.what();
    }
}

} // namespace
} // namespace pdw::sim

namespace pdw::sim {
namespace {

// An exact clamp: the held region's boundary at the support x = 0, wherever the edges fall (a
// strand from x = -1.3 mm, edges of L / N). The patch gets a node on the boundary and the held
// edge ends there, so the tip deflection PL^3/3EI converges at second order from the boundary
// (a held region used to clamp at the middle of its last held edge: 7.6 % at 1 mm edges).
TEST(Validation, HeldRegionClampsExactlyAtItsBoundary) {
    const double L = 20, P = 1e-4;
    const double exact = P * L * L * L / (3 * EI);
    double prev = 1e9;
    for (int N : {10, 20, 40}) {
        const double h = L / N;
        char buf[1024];
        std::snprintf(buf, sizeof buf, R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "b",
          "interpolation": "polyline", "points": [[-1.3, 0], [20, 0]]}],
          "simulation": {"max_edge_mm": %.17g, "steps": 1,
            "fix": [{"region": {"min_mm": [-2, -1], "max_mm": [0, 1]}}],
            "forces": [{"at_mm": [20, 0], "force_N": [0, %.17g]}]}})",
                      h, P);
        auto d = design::parse_design(buf, "clamp.json");
        auto g = design::build_strand_graph(d);
        auto r = simulate(g, *d.simulation, SEC);
        ASSERT_TRUE(r.converged) << r.reason;
        const auto& rod = r.network->rods()[0];
        double tip = r.network->vertex_position(rod.v.back()).y;
        double err = std::abs(tip - exact) / exact;
        EXPECT_LT(err, prev / 3) << N << " edges: " << err;
        if (N == 20) {
            EXPECT_LT(err, 0.01) << "1 mm edges: " << tip << " vs " << exact;
        }
        prev = err;
    }
}

// The main job's check warns about a sliding crossing whose slider meets a fixed feature (a
// fused crossing, a strand end) within the sliding gap on both sides: it cannot slide. One row
// over three columns; the middle crossing slides (the row is the slider), its neighbours are
// fused `pitch` away on either side.
std::vector<std::string> sliding_warnings(double pitch, double gap) {
    char buf[1024];
    std::snprintf(buf, sizeof buf, R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g",
      "rows": 1, "columns": 3, "pitch_mm": %.17g, "overhang_mm": 3}],
      "overrides": [{"at_mm": [0, 0], "type": "sliding", "slider": "g.row1"}]})",
                  pitch);
    auto d = design::parse_design(buf, "stuck.json");
    auto g = design::build_strand_graph(d);
    ModelOptions mo;
    mo.sliding_gap_mm = gap;
    std::vector<std::string> out;
    for (const auto& w : validate_design(d, g, SEC, mo).warnings)
        if (w.find("cannot slide") != std::string::npos)
            out.push_back(w);
    return out;
}

TEST(Validation, WarnsAboutSlidingCrossingsThatCannotSlide) {
    // 0.55 mm to the fused neighbours on both sides, 0.5 mm gap: stuck (within 0.1 mm).
    auto w = sliding_warnings(0.55, 0.5);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("1 sliding crossing cannot slide"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("within 0.5 mm on both sides"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find(": 2"), std::string::npos) << w[0] << " (crossing 2 is the middle one)";
    // Room on both sides, or a smaller gap: free to slide, no warning.
    EXPECT_TRUE(sliding_warnings(2.0, 0.5).empty());
    EXPECT_TRUE(sliding_warnings(0.55, 0.3).empty());
}

} // namespace
} // namespace pdw::sim

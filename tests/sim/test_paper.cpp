// The paper's operating point (finite strain from rest) and the authors' model explained by
// measurement: each difference between their formulation and ours is an option of our model,
// and adopting their values moves our numbers to theirs (docs/simulation.md).
#include "design/design.hpp"
#include "job/job.hpp"
#include "sim/homogenize.hpp"
#include "sim_fixtures.hpp"
#include "support/examples.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

namespace pdw::sim {
namespace {

using K = ModelOptions::MacroKinematics;

struct Setting {
    double max_edge_mm = 0.25;
    int edges_per_link = 16;
    double joint_coupling = 1;
    K kinematics = K::UniaxialStress;
};

DirectionSample one(const design::Design& d, double strain, double theta, const Setting& s) {
    HomogenizationOptions o;
    o.strain = strain;
    o.thetas_deg = {theta};
    o.max_edge_mm = s.max_edge_mm;
    o.min_edges_per_link = s.edges_per_link;
    o.model.joint_coupling = s.joint_coupling;
    o.model.macro = s.kinematics;
    o.model_kind = design::SimModel::Planar;
    auto r = homogenize(d, Section{}, o);
    EXPECT_TRUE(r.converged) << r.reason;
    return r.samples.at(0);
}

// The authors' fused grid at 45 degrees and 10 % strain: E = 1.44 N/mm, nu ~ 1.1 (their code,
// rebuilt); ours 4.84 N/mm. Two differences account for it: their rods have 1 mm edges (4 per
// 4 mm link; 16 160 DoFs for their 20 x 20 cell), and their fused joint couples each edge to
// the joint frame with half the weight of a rod vertex over the whole edge (Joint.cpp scales
// it by 0.5), a quarter of the clamp ours is. Both together reproduce their numbers; either
// alone does not. Their joint is a spring of stiffness ~ EI / (2 l) for edge length l, so their
// answer depends on the mesh (it tends to ours as the edges shrink).
TEST(Paper, AuthorsFusedGridAt45DegreesIsTheirJointAndTheirMesh) {
    auto d = pdw::test::load_example("grid-fused-20x20.json");
    const Setting ours;
    const Setting theirs{1.0, 4, 0.25};
    const Setting mesh_only{1.0, 4, 1};
    const Setting joint_only{0.25, 16, 0.25};
    auto o = one(d, 0.1, 45, ours), t = one(d, 0.1, 45, theirs);
    EXPECT_NEAR(o.e_n_per_mm, 4.84, 0.02 * 4.84);
    EXPECT_NEAR(t.e_n_per_mm, 1.44, 0.03 * 1.44) << "authors' constants";
    EXPECT_NEAR(t.nu, 1.1, 0.05);
    EXPECT_GT(one(d, 0.1, 45, mesh_only).e_n_per_mm, 2.5 * 1.44);
    EXPECT_GT(one(d, 0.1, 45, joint_only).e_n_per_mm, 1.8 * 1.44);
    // Their joint stiffens as the edges shrink: 2.22 N/mm at 0.5 mm edges against 1.42 at 1 mm.
    const double half_mm = one(d, 0.1, 45, {0.5, 8, 0.25}).e_n_per_mm;
    EXPECT_GT(half_mm, 1.3 * t.e_n_per_mm);
    EXPECT_LT(half_mm, o.e_n_per_mm);
    // Along the strands nothing bends: every setting gives EA / pitch.
    EXPECT_NEAR(one(d, 0.1, 0, theirs).e_n_per_mm, Section{}.ea() / 4, 1e-3 * 171.8);
}

// Squares Type 2 pulled across its sliders (90 degrees): the paper reports a finite stiffness.
// Under uniaxial stress (our default) and between the grips of a long strip the cell is a
// mechanism at finite strain: the squares turn and the rows slide past each other (a sheared
// deck of cards grows in height: C_yy = 1 + gamma^2), so the secant modulus collapses within
// 1 % strain although the tangent at rest is finite. The authors' periodic constraint (every
// pair's stretch along the load prescribed) keeps lines across the load from turning, which
// blocks that mechanism: finite, as in the paper.
TEST(Paper, SquaresType2VerticalIsFiniteOnlyWhereTheCellCannotTurn) {
    auto d = pdw::test::load_example("squares-type2.json");
    const double strain = 0.02;
    Setting s;
    auto free_cell = one(d, strain, 90, s);
    s.kinematics = K::LongStrip;
    auto strip = one(d, strain, 90, s);
    s.kinematics = K::Authors;
    auto authors = one(d, strain, 90, s);
    EXPECT_LT(free_cell.e_n_per_mm, 0.03 * authors.e_n_per_mm);
    EXPECT_LT(strip.e_n_per_mm, 0.03 * authors.e_n_per_mm);
    EXPECT_GT(authors.e_n_per_mm, 0.3);
    // The mechanism is a macro shear many times the applied strain; blocked, none.
    EXPECT_GT(std::abs(free_cell.shear), 2.0);
    EXPECT_GT(std::abs(strip.shear), 2.0);
    EXPECT_LT(std::abs(authors.shear), 1e-3);
}

// Where no mechanism can turn the cell, the three kinematics give the same material: at a
// strain of 1e-4 every one equals the small-strain tangent (squares Type 3 at 30 degrees, where
// the cell's response has a shear part).
TEST(Paper, CellBoundariesAgreeAtSmallStrain) {
    auto d = pdw::test::load_example("squares-type3.json");
    HomogenizationOptions o;
    o.thetas_deg = {30};
    o.max_edge_mm = 0.25;
    const double tangent = homogenize(d, Section{}, o).samples.at(0).e_n_per_mm;
    for (K k : {K::UniaxialStress, K::LongStrip, K::Authors}) {
        Setting s;
        s.kinematics = k;
        EXPECT_NEAR(one(d, 1e-4, 30, s).e_n_per_mm, tangent, 5e-3 * tangent) << to_string(k);
    }
}

// ---- The paper's figures at its 10 % strain, our own unit cells, the model as `preview` runs
// it (printed sliding limits, the channels' bias, auto planar/3D; docs/simulation.md table).

HomogenizationResult paper(const std::string& name, double strain,
                           const std::vector<double>& thetas, double h = 0.25) {
    auto d = pdw::test::load_example(name);
    HomogenizationOptions o;
    o.strain = strain;
    o.thetas_deg = thetas;
    o.max_edge_mm = h;
    o.min_edges_per_link = h > 0.3 ? 8 : 16;
    auto r = job::preview(d, o);
    EXPECT_TRUE(r.converged) << name << ": " << r.reason;
    return r;
}
using test::at;

// Fig. 4: the 45-degree stiffness of the 2 x 2 grid assignments at 10 %, ordered by how much is
// fused (ours: sliding ~0 < one 0.64 < two on a diagonal 1.25 < two in a row or column
// 1.64-1.67 < three 2.87 < all 4.84 N/mm).
TEST(Paper, Fig4GridAssignmentsAt45DegreesOrderedByWhatIsFused) {
    std::vector<double> e;
    for (const char* n : {"grid-sliding-20x20.json", "fig4-cell-one-fused.json",
                          "fig4-cell-two-fused-diagonal.json", "fig4-cell-two-fused-row.json",
                          "fig4-cell-three-fused.json", "grid-fused-20x20.json"})
        e.push_back(at(paper(n, 0.1, {45}), 45));
    EXPECT_LT(e[0], 1e-3);
    for (std::size_t i = 1; i < e.size(); ++i)
        EXPECT_GT(e[i], 1.15 * e[i - 1]) << i;
    const double column = at(paper("fig4-cell-two-fused-column.json", 0.1, {45}), 45);
    EXPECT_GT(column, e[2]);
    EXPECT_LT(column, e[4]);
    // The one-fused cell buckles out of plane near its strands (15 degrees; the 3D check finds
    // it and the buckled state carries less).
    const auto one = paper("fig4-cell-one-fused.json", 0.1, {15});
    const auto& b = one.samples.at(0);
    EXPECT_EQ(b.model, "3d");
    EXPECT_LT(b.e_n_per_mm, b.e_planar);
}

// Fig. 6 at 10 %: Type 1 (all fused) is the stiffest and quasi-isotropic; Type 3 is mirror
// symmetric about the lattice axes (E(45) = E(135)); Type 4 breaks that symmetry.
TEST(Paper, Fig6SquaresTypesAtTenPercent) {
    auto t1 = paper("squares-type1.json", 0.1, {0, 22.5, 45, 67.5, 90, 112.5, 135, 157.5});
    const double t1_min = t1.e_min(), t1_max = t1.e_max();
    EXPECT_LT(t1_max / t1_min, 2.5);
    auto t3 = paper("squares-type3.json", 0.1, {45, 135}, 0.5);
    auto t4 = paper("squares-type4.json", 0.1, {45, 135}, 0.5);
    EXPECT_NEAR(at(t3, 45), at(t3, 135), 1e-3 * at(t3, 45));
    EXPECT_GT(std::abs(at(t4, 45) - at(t4, 135)), 0.03 * at(t4, 45));
    EXPECT_GT(t1_min, std::max({at(t3, 45), at(t4, 45), at(t4, 135)}));
}

// Why Type 4 is only mildly anisotropic in our model (max/min 1.33 against Type 3's 2.6):
// Type 3's softness along the diagonals is a sliding mechanism of the whole cell, and fusing a
// single crossing of its eight already locks most of it. E(45) at 10 %: Type 3 0.163; one
// crossing of the bottom-left corner fused (either one) 0.26; both (Type 4) 0.40; along the
// axes they stay within 0.33-0.42 (docs/simulation.md).
TEST(Paper, Type4IsMildBecauseOneFusedCrossingLocksTypeThreesDiagonalMechanism) {
    auto variant = [](const char* types) {
        std::string json = R"({"pdwcam": 1, "patterns": [{"type": "squares", "id": "sq",
            "rows": 5, "columns": 5, "side_mm": 12, "overlap": 0.3, "interleaved": true,
            "connections": {"cell": {"types": [[)" +
                           std::string(types) + "]]}}}]}";
        return design::parse_design(json, "variant.json");
    };
    auto run = [](const design::Design& d) {
        HomogenizationOptions o;
        o.strain = 0.1;
        o.thetas_deg = {0, 45, 90};
        o.max_edge_mm = 0.5;
        o.min_edges_per_link = 8;
        auto r = job::preview(d, o);
        EXPECT_TRUE(r.converged) << r.reason;
        return r;
    };
    const auto t3 = run(variant(R"(["H", "V", "H", "V", "H", "V", "H", "V"])"));
    const auto one = run(variant(R"(["F", "V", "H", "V", "H", "V", "H", "V"])"));
    const auto t4 = run(variant(R"(["F", "F", "H", "V", "H", "V", "H", "V"])"));
    // Type 3: soft along the diagonal, twice as stiff along the axes.
    EXPECT_LT(at(t3, 45), 0.5 * at(t3, 0));
    // One fused crossing: the diagonal 1.4x stiffer at least; both: 2x, as stiff as the axes
    // within 15 %, while the axes change by less than 20 %.
    EXPECT_GT(at(one, 45), 1.4 * at(t3, 45));
    EXPECT_GT(at(t4, 45), 2 * at(t3, 45));
    EXPECT_NEAR(at(t4, 45), at(t4, 0), 0.15 * at(t4, 0));
    EXPECT_NEAR(at(t4, 0), at(t3, 0), 0.2 * at(t3, 0));
    std::printf("E(0, 45, 90) at 10 %%: Type 3 %.3f %.3f %.3f, one fused %.3f %.3f %.3f, Type 4 "
                "%.3f %.3f %.3f N/mm\n",
                at(t3, 0), at(t3, 45), at(t3, 90), at(one, 0), at(one, 45), at(one, 90), at(t4, 0),
                at(t4, 45), at(t4, 90));
}

// Fig. 7: squares Type 2 across its sliders (90 degrees) at 10 % vs 30 %: a mechanism at 10 %
// (the cell turns), finite at 30 % once two channels on one slider meet (that limit engages
// at ~16 %); along its sliders (0 degrees) a mechanism at both (the printed limits engage at
// ~37 %).
TEST(Paper, Fig7SquaresType2FiniteOnceTheLimitsEngage) {
    auto ten = paper("squares-type2.json", 0.1, {0, 90}, 0.5);
    auto thirty = paper("squares-type2.json", 0.3, {0, 90}, 0.5);
    EXPECT_GT(at(thirty, 90), 30 * at(ten, 90));
    EXPECT_GT(at(thirty, 90), 0.1);
    EXPECT_TRUE(thirty.samples.at(1).limits_engaged);
    EXPECT_LT(at(ten, 0), 1e-3 * at(thirty, 90));
    EXPECT_LT(at(thirty, 0), 1e-3 * at(thirty, 90));
}

// Fig. 8 at 10 %: fused circles orthotropic (mirror symmetric about the lattice axes, nearly
// isotropic: max/min 1.05); sliding circles softer, anisotropic (1.8) and different along the
// two diagonals (the slider is the left or lower circle of each lens).
TEST(Paper, Fig8CirclesFusedOrthotropicSlidingAnisotropic) {
    const std::vector<double> th = {0, 22.5, 45, 67.5, 90, 112.5, 135, 157.5};
    auto fused = paper("circles-fused.json", 0.1, th);
    auto sliding = paper("circles-sliding.json", 0.1, th);
    for (double t : {22.5, 45.0, 67.5})
        EXPECT_NEAR(at(fused, t), at(fused, 180 - t), 1e-3 * at(fused, t)) << t;
    EXPECT_LT(fused.e_max() / fused.e_min(), 1.2);
    EXPECT_GT(sliding.e_max() / sliding.e_min(), 1.4);
    EXPECT_GT(std::abs(at(sliding, 45) - at(sliding, 135)), 0.05 * at(sliding, 45));
    EXPECT_LT(sliding.e_max(), fused.e_min());
}

} // namespace
} // namespace pdw::sim

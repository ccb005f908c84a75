// The paper's operating point (finite strain from rest) and the authors' model explained by
// measurement: each difference between their formulation and ours is an option of our model,
// and adopting their values moves our numbers to theirs (docs/simulation.md).
#include "sim/homogenize.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace pdw::sim {
namespace {

using K = ModelOptions::MacroKinematics;

design::Design example(const std::string& name) {
    return design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name);
}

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
    auto d = example("grid-fused-20x20.json");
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
    // Their joint softens with the mesh: at 0.5 mm edges it is twice as stiff as at 1 mm.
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
    auto d = example("squares-type2.json");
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
    auto d = example("squares-type3.json");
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

} // namespace
} // namespace pdw::sim

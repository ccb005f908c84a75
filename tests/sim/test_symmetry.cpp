// The cell's point symmetries (sim/symmetry.hpp): found on the model, so a slider's direction,
// a fused crossing or a turned pattern decide them; and a sweep that gives a direction the
// mapped solution of another gives what solving it gives.
#include "sim/homogenize.hpp"
#include "sim/network.hpp"
#include "sim/symmetry.hpp"
#include "support/examples.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace pdw::sim {
namespace {

const Section SEC{};
constexpr double PI = std::numbers::pi;

std::vector<std::string> symmetries_of(const design::Design& d) {
    std::string why;
    auto cell = find_unit_cell(d, &why);
    EXPECT_TRUE(cell) << why;
    if (!cell)
        return {};
    ModelOptions mo; // as homogenize discretises the cell
    const HomogenizationOptions ho;
    mo.max_edge_mm = ho.max_edge_mm;
    mo.min_edges_per_link = ho.min_edges_per_link;
    auto pm = build_periodic_model(d, *cell, SEC, mo);
    std::vector<std::string> out;
    for (const auto& s : direction_symmetries(*pm.network))
        out.push_back(s.describe());
    std::sort(out.begin(), out.end());
    return out;
}

using Names = std::vector<std::string>;

// What the cells' strands, crossings and sliders allow, as their designs say: the fused grid
// and squares Type 1 have the square's symmetries; squares Type 2's sliders all run along x
// (no diagonal mirror, no quarter turn); Type 4's two fused crossings keep only the diagonal
// mirror; the sliding circles' mirror is the diagonal one.
TEST(Symmetry, FindsTheMirrorsAndTurnsOfThePapersCells) {
    const Names square{"mirror about 0 deg", "mirror about 45 deg", "turn by 90 deg"};
    EXPECT_EQ(symmetries_of(test::load_example("grid-fused-20x20.json")), square);
    EXPECT_EQ(symmetries_of(test::load_example("squares-type1.json")), square);
    EXPECT_EQ(symmetries_of(test::load_example("squares-type3.json")), square);
    EXPECT_EQ(symmetries_of(test::load_example("squares-type2.json")), Names{"mirror about 0 deg"});
    EXPECT_EQ(symmetries_of(test::load_example("squares-type4.json")),
              Names{"mirror about 45 deg"});
    EXPECT_EQ(symmetries_of(test::load_example("circles-sliding.json")),
              Names{"mirror about 45 deg"});
    EXPECT_EQ(symmetries_of(test::load_example("grid-sliding-20x20.json")),
              Names{"mirror about 0 deg"});
}

// A pattern turned by 20 degrees keeps its symmetries, turned with it: the fused grid all of
// the square's, the sliding circles their diagonal mirror (at 65 degrees now).
TEST(Symmetry, ATurnedCellKeepsItsMirrorsTurned) {
    auto c = test::load_example("circles-sliding.json");
    c.patterns[0].rotation_deg = 20;
    EXPECT_EQ(symmetries_of(c), Names{"mirror about 65 deg"});
    auto g = test::load_example("grid-fused-20x20.json");
    g.patterns[0].rotation_deg = 20;
    EXPECT_EQ(symmetries_of(g),
              (Names{"mirror about 20 deg", "mirror about 65 deg", "turn by 90 deg"}));
}

// Orbits of 8 directions at 22.5 degree steps under the mirror about 0: 0 and 90 map onto
// themselves, the others pair up (theta with 180 - theta), the first of each pair solved.
TEST(Symmetry, OrbitsPairEachDirectionWithItsImage) {
    std::vector<double> thetas;
    for (int k = 0; k < 8; ++k)
        thetas.push_back(k * PI / 8);
    const DirectionOrbits o = direction_orbits(thetas, {DirectionSymmetry{true, 0}});
    EXPECT_EQ(o.solved, 5);
    EXPECT_EQ(o.source, (std::vector<int>{0, 1, 2, 3, 4, 3, 2, 1}));
    EXPECT_EQ(o.mirrored, (std::vector<char>{0, 0, 0, 0, 0, 1, 1, 1}));
    // With the quarter turn besides, 22.5 and 67.5 degrees (a mirror pair through 45) join.
    const DirectionOrbits q =
        direction_orbits(thetas, {DirectionSymmetry{true, 0}, DirectionSymmetry{false, PI / 2}});
    EXPECT_EQ(q.solved, 3);
    EXPECT_EQ(q.source[3], 1);
    EXPECT_EQ(q.source[4], 0);
    EXPECT_EQ(q.mirrored[3], 1);
}

// A sweep at the paper's 10 % with the images against one that solves every direction: the
// same E and nu (to 1e-6 of the largest E: mechanism directions carry round-off), the shear
// negated by a mirror, and the images cost no iterations.
TEST(Homogenize, SymmetryImagesEqualTheSolvedDirections) {
    for (const char* example : {"grid-fused-20x20.json", "circles-sliding.json",
                                "squares-type4.json", "fig4-cell-one-fused.json"}) {
        SCOPED_TRACE(example);
        auto d = test::load_example(example);
        HomogenizationOptions o;
        o.strain = 0.1;
        o.directions = 12;
        o.use_symmetry = false;
        const auto all = homogenize(d, SEC, o);
        o.use_symmetry = true;
        const auto images = homogenize(d, SEC, o);
        ASSERT_EQ(all.samples.size(), images.samples.size());
        EXPECT_LT(images.solved_directions, static_cast<int>(images.samples.size()));
        EXPECT_FALSE(images.symmetries.empty());
        const double emax = all.e_max();
        int mapped = 0;
        for (std::size_t k = 0; k < all.samples.size(); ++k) {
            const auto &x = all.samples[k], &y = images.samples[k];
            SCOPED_TRACE(x.theta_deg);
            ASSERT_TRUE(x.converged && y.converged);
            EXPECT_EQ(x.theta_deg, y.theta_deg);
            EXPECT_EQ(x.model, y.model);
            EXPECT_NEAR(x.e_n_per_mm, y.e_n_per_mm, 1e-6 * emax);
            EXPECT_NEAR(x.nu, y.nu, 1e-6 * std::max(1.0, std::abs(x.nu)));
            EXPECT_NEAR(x.shear, y.shear, 1e-6 * std::max(1.0, std::abs(x.shear)));
            if (y.image_of_deg >= 0) {
                ++mapped;
                EXPECT_EQ(y.iterations, 0);
                EXPECT_EQ(y.load_steps, 0);
            } else {
                EXPECT_GT(y.load_steps, 0);
            }
        }
        EXPECT_EQ(mapped, static_cast<int>(images.samples.size()) - images.solved_directions);
    }
}

} // namespace
} // namespace pdw::sim

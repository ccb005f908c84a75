// Bloch waves against the supercells they stand for: the Hessian of an N x N supercell at a
// periodic state is block-circulant, so its spectrum is the union of the unit cell's H(k) over
// the N^2 waves k = 2 pi m / N. Checked on dense matrices of coarse cells (fused and sliding
// crossings, closed rods across the cell boundary, phases other than +-1), then the verdicts
// of the scan against those of the supercells.
#include "sim/bloch.hpp"
#include "sim/homogenize.hpp"
#include "sim/linear_solver.hpp"
#include "sim/network.hpp"
#include "sim/newton.hpp"
#include "sim/supercell.hpp"
#include "support/examples.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <random>

namespace pdw::sim {
namespace {

const Section SEC{};

// A planar, stressed, non-equilibrium periodic state of the cell (macro strain along theta,
// positions, slides and joint angles perturbed in the plane): the identity holds at any
// periodic state, and the supercell copies planar states exactly.
void planar_state(RodNetwork& net, double theta, unsigned seed) {
    net.set_macro_direction(theta);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    auto& q = net.state();
    for (std::size_t i = 0; i < q.size(); ++i) {
        switch (net.kind(i)) {
        case DofKind::X:
        case DofKind::Y:
            q[i] += 0.05 * u(rng);
            break;
        case DofKind::Slide:
            q[i] += 0.1 * u(rng);
            break;
        case DofKind::JointZ:
            q[i] += 0.05 * u(rng);
            break;
        default:
            break;
        }
    }
    q[net.dof_macro()] = 0.06;
    q[net.dof_macro() + 1] = -0.03;
    q[net.dof_macro() + 2] = 0.01;
    net.update_frames();
}

// Eigenvalues of the pencil (H, D) (D diagonal), sorted.
std::vector<double> pencil_eigenvalues(const Eigen::MatrixXcd& h, const std::vector<double>& d) {
    const auto n = h.rows();
    Eigen::MatrixXcd s(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j)
            s(i, j) = h(i, j) / std::sqrt(d[i] * d[j]);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(s, Eigen::EigenvaluesOnly);
    std::vector<double> out(es.eigenvalues().data(), es.eigenvalues().data() + n);
    std::sort(out.begin(), out.end());
    return out;
}

// H(k) for k = 2 pi (t1, t2) as a dense Hermitian matrix, and its DoFs' lumped scale.
Eigen::MatrixXcd wave_matrix(const BlochStability& bloch, const RodNetwork& net, double t1,
                             double t2, std::vector<double>& scale) {
    std::vector<double> re, im;
    bloch.dense(net, t1, t2, re, im, scale);
    const auto n = static_cast<Eigen::Index>(scale.size());
    Eigen::MatrixXcd h(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j)
            h(i, j) = {re[i * n + j], im[i * n + j]};
    return h;
}

// The example's unit cell (a test failure when it has none).
UnitCell cell_of(const design::Design& d) {
    std::string why;
    auto cell = find_unit_cell(d, &why);
    EXPECT_TRUE(cell) << why;
    return cell ? *cell : UnitCell{};
}

// Two sweeps agree direction by direction (model, buckled supercell, convergence, iterations,
// E and nu to 1e-12); returns how many directions were continued in 3D on a supercell.
int expect_same_samples(const HomogenizationResult& a, const HomogenizationResult& b) {
    EXPECT_EQ(a.samples.size(), b.samples.size());
    int buckled = 0;
    for (std::size_t k = 0; k < std::min(a.samples.size(), b.samples.size()); ++k) {
        const auto &x = a.samples[k], &y = b.samples[k];
        SCOPED_TRACE(x.theta_deg);
        EXPECT_EQ(x.theta_deg, y.theta_deg);
        EXPECT_EQ(x.model, y.model);
        EXPECT_EQ(x.mode_cells, y.mode_cells);
        EXPECT_EQ(x.converged, y.converged);
        EXPECT_EQ(x.iterations, y.iterations);
        EXPECT_NEAR(x.e_n_per_mm, y.e_n_per_mm, 1e-12 * std::abs(x.e_n_per_mm));
        EXPECT_NEAR(x.nu, y.nu, 1e-12 * std::abs(x.nu) + 1e-15);
        buckled += x.model == "3d" && x.mode_cells > 1;
    }
    return buckled;
}

struct Case {
    const char* example;
    int tiles;
    double max_edge_mm;
};

TEST(Bloch, WavesOfTheCellAreTheSupercellsSpectrum) {
    for (const Case& c :
         {Case{"fig4-cell-three-fused.json", 3, 2.0}, Case{"squares-type4.json", 2, 4.0},
          Case{"circles-sliding.json", 2, 4.0}}) {
        SCOPED_TRACE(c.example);
        auto d = test::load_example(c.example);
        const UnitCell cell = cell_of(d);
        ASSERT_FALSE(cell.kind.empty());
        ModelOptions mo;
        mo.max_edge_mm = c.max_edge_mm;
        auto unit = build_periodic_model(d, cell, SEC, mo);
        auto super = build_periodic_model(d, cell, SEC, mo, c.tiles);
        RodNetwork& u = *unit.network;
        RodNetwork& s = *super.network;
        const double theta = 0.4;
        planar_state(u, theta, 7);
        map_to_supercell(u, s, cell.a1, cell.a2, theta);

        BlochStability bloch(u);
        ASSERT_TRUE(bloch.supported());
        std::vector<double> waves;
        for (int m1 = 0; m1 < c.tiles; ++m1)
            for (int m2 = 0; m2 < c.tiles; ++m2) {
                std::vector<double> scale;
                const Eigen::MatrixXcd h = wave_matrix(bloch, u, static_cast<double>(m1) / c.tiles,
                                                       static_cast<double>(m2) / c.tiles, scale);
                ASSERT_LT((h - h.adjoint()).norm(), 1e-9 * h.norm()) << "H(k) is not Hermitian";
                auto ev = pencil_eigenvalues(h, scale);
                waves.insert(waves.end(), ev.begin(), ev.end());
            }
        std::sort(waves.begin(), waves.end());

        // The supercell's Hessian over the same DoFs: all but its macro strain.
        auto full = s.hessian_full_dense(s.state());
        std::vector<std::size_t> keep;
        for (std::size_t i = 0; i < s.dof_count(); ++i)
            if (s.kind(i) != DofKind::Macro)
                keep.push_back(i);
        const auto n = static_cast<Eigen::Index>(keep.size());
        ASSERT_EQ(static_cast<std::size_t>(n), waves.size());
        Eigen::MatrixXcd hs(n, n);
        std::vector<double> ds(keep.size());
        for (Eigen::Index i = 0; i < n; ++i) {
            ds[i] = s.dof_scale(keep[i]);
            for (Eigen::Index j = 0; j < n; ++j)
                hs(i, j) = full[keep[i] * s.dof_count() + keep[j]];
        }
        auto ref = pencil_eigenvalues(hs, ds);
        double top = 0, worst = 0;
        for (double v : ref)
            top = std::max(top, std::abs(v));
        for (std::size_t k = 0; k < ref.size(); ++k)
            worst = std::max(worst, std::abs(ref[k] - waves[k]));
        EXPECT_LT(worst, 1e-9 * top) << "largest eigenvalue " << top;
        // Not vacuous: the state is stressed enough to have negative eigenvalues.
        EXPECT_LT(ref.front(), 0);
    }
}

// The sweep with the waves scanned gives every direction the verdict, the buckled supercell and
// the values that assembling the supercells gives (compressed cells, which buckle in long
// waves).
TEST(Bloch, SweepsGiveTheSupercellsVerdicts) {
    struct Sweep {
        const char* example;
        double strain;
    };
    for (const Sweep& c :
         {Sweep{"grid-fused-20x20.json", -0.04}, Sweep{"squares-type1.json", -0.1}}) {
        SCOPED_TRACE(c.example);
        auto d = test::load_example(c.example);
        HomogenizationOptions o;
        o.directions = 6;
        o.strain = c.strain;
        auto waves = homogenize(d, SEC, o);
        o.bloch_waves = false;
        auto cells = homogenize(d, SEC, o);
        EXPECT_NE(waves.model_reason.find("Bloch waves"), std::string::npos) << waves.model_reason;
        EXPECT_EQ(waves.stability_check, "bloch-waves");
        EXPECT_EQ(cells.stability_check, "supercell");
        EXPECT_EQ(waves.stability_cells, 4);
        EXPECT_EQ(cells.stability_cells, 4);
        // The same path: the supercell's reference frames are transported from its rest state
        // at every mapping (before, they carried the history of the states it was given, and the
        // buckled grid's E differed by 2e-7).
        const int buckled = expect_same_samples(waves, cells);
        EXPECT_GT(buckled, 0) << "no direction buckled on a supercell: the test is vacuous";
    }
}

// The scan's verdict on the sparse real form against the dense spectra of the waves, on a
// compressed cell (affine states, strain ladder): long waves go unstable first, so some rung
// is unstable in the 4 x 4 supercell's waves only, which the scan must report as 4 (and the
// 2 x 2 scan as stable there).
TEST(Bloch, ScanFindsTheSmallestSupercellThatBuckles) {
    auto d = test::load_example("grid-fused-20x20.json");
    const UnitCell cell = cell_of(d);
    ASSERT_FALSE(cell.kind.empty());
    auto unit = build_periodic_model(d, cell, SEC, ModelOptions{});
    RodNetwork& net = *unit.network;
    const auto rest = net.snapshot();
    BlochStability bloch(net);
    ASSERT_TRUE(bloch.supported());
    const double neutral = 1e-14;
    int only_long = 0;
    for (double strain : {-0.0005, -0.001, -0.002, -0.004, -0.008, -0.016, -0.032}) {
        SCOPED_TRACE(strain);
        net.restore(rest);
        net.set_macro_direction(0.2);
        auto& q = net.state();
        q[net.dof_macro()] = strain;
        // Affine: every node moved by the macro strain (the images follow through the DoFs).
        const double c = std::cos(0.2), s = std::sin(0.2);
        for (std::size_t i = 0; i < net.nodes().size(); ++i) {
            const Vec3 p = net.nodes()[i].rest;
            const double along = strain * (c * p.x + s * p.y);
            q[3 * i] += along * c;
            q[3 * i + 1] += along * s;
        }
        net.update_frames();
        // The lowest eigenvalue of the waves of 2 x 2 and of 4 x 4 (those not of 2 x 2).
        double low2 = 1e300, low4 = 1e300;
        for (int m1 = 0; m1 < 4; ++m1)
            for (int m2 = 0; m2 < 4; ++m2) {
                if (m1 == 0 && m2 == 0)
                    continue;
                std::vector<double> scale;
                const Eigen::MatrixXcd h = wave_matrix(bloch, net, m1 / 4.0, m2 / 4.0, scale);
                const double low = pencil_eigenvalues(h, scale).front();
                double& into = m1 % 2 == 0 && m2 % 2 == 0 ? low2 : low4;
                into = std::min(into, low);
            }
        const int expect = low2 < -neutral ? 2 : low4 < -neutral ? 4 : 0;
        only_long += expect == 4;
        const BlochVerdict v4 = bloch.scan(net, 4, neutral);
        EXPECT_EQ(v4.stable ? 0 : v4.cells, expect) << "lowest " << low2 << " (2 x 2), " << low4;
        EXPECT_EQ(bloch.scan(net, 2, neutral).stable, !(low2 < -neutral));
        if (v4.stable) {
            EXPECT_EQ(v4.waves, 9); // 15 waves, 6 of them the conjugates of others
        }
    }
    EXPECT_GT(only_long, 0) << "no rung unstable in long waves only: the test is vacuous";
}

// A cell turned by 20 deg: the supercell's strands are splines of their own whose points at
// equal arc length differ from the unit cell's by up to 0.6 um, and round-off puts equal places
// either side of a quantum of the lookup. Every supercell node finds its counterpart, and the
// rest state maps onto the supercell's own rest state.
TEST(Supercell, MapsTheStateOfATurnedCell) {
    auto d = test::load_example("squares-type3.json");
    d.patterns[0].rotation_deg = 20;
    const UnitCell cell = cell_of(d);
    ASSERT_FALSE(cell.kind.empty());
    auto unit = build_periodic_model(d, cell, SEC, ModelOptions{});
    auto super = build_periodic_model(d, cell, SEC, ModelOptions{}, 2);
    RodNetwork& s = *super.network;
    const auto rest = s.state();
    ASSERT_NO_THROW(map_to_supercell(*unit.network, s, cell.a1, cell.a2, 0.3));
    double worst = 0;
    for (std::size_t i = 0; i < s.nodes().size(); ++i)
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(s.state()[3 * i + c] - rest[3 * i + c]));
    EXPECT_LT(worst, 1e-3) << "mm";
}

// Directions solved on several threads, each on its own copy of the cell, give the samples one
// thread gives: each direction is loaded from rest and the supercells it buckles on are mapped
// from their rest frames, whatever was solved on them before.
TEST(Homogenize, ThreadsDoNotChangeTheSamples) {
    struct Sweep {
        const char* example;
        double strain;
        int directions;
    };
    for (const Sweep& c :
         {Sweep{"grid-fused-20x20.json", -0.04, 8}, Sweep{"fig4-cell-one-fused.json", 0.1, 24}}) {
        SCOPED_TRACE(c.example);
        auto d = test::load_example(c.example);
        HomogenizationOptions o;
        o.directions = c.directions;
        o.strain = c.strain;
        o.threads = 1;
        auto one = homogenize(d, SEC, o);
        o.threads = 3;
        auto three = homogenize(d, SEC, o);
        EXPECT_EQ(one.iterations, three.iterations);
        EXPECT_EQ(one.model_reason, three.model_reason);
        const int buckled = expect_same_samples(one, three);
        EXPECT_GT(buckled, 1) << "directions buckled on supercells, one after the other";
    }
}

} // namespace
} // namespace pdw::sim

// Every energy term: gradient and Hessian against central finite differences on random
// configurations; rigid motions give zero gradient; the rest state has zero energy and force.
#include "design/design.hpp"
#include "sim/closed_form.hpp"
#include "sim/energies.hpp"
#include "sim/homogenize.hpp"
#include "sim/network.hpp"
#include "sim/rod_math.hpp"
#include "sim_fixtures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <gtest/gtest.h>
#include <random>

namespace pdw::sim {
namespace {

using test::check_derivatives;
using test::graph_of;
using test::randomize;

const char* CIRCLE_AND_LINE = R"({"pdwcam": 1, "connections": {"default": "fused"}, "patterns": [
  {"type": "circles", "id": "c", "rows": 1, "columns": 2, "radius_mm": 5, "overlap": 0.3,
   "connections": {"default": "sliding", "slider": "first"}},
  {"type": "curve", "id": "bar", "interpolation": "polyline", "points": [[-12, 1], [12, 1.5]],
   "connections": {"default": "sliding", "slider": "self"}}]})";

const char* SQUARES = R"({"pdwcam": 1, "patterns": [{"type": "squares", "id": "q", "rows": 2,
  "columns": 2, "side_mm": 6, "overlap": 0.2, "connections": {"cell": {"types": [[["F", "H", "V",
  "F", "H", "F", "V", "H"]]]}}}]})";

void check_all_terms(RodNetwork& net) {
    for (int t = 0; t < TERM_COUNT; ++t)
        check_derivatives(net, 1u << t, to_string(static_cast<Term>(t)));
}

// The rotation vector of a joint's step (the secant predictor's) inverts rotate_by: from tiny
// angles (the series branch) to 3 rad, about random axes, to 1e-12.
TEST(Energies, RotationVectorInvertsRotateBy) {
    unsigned seed = 7u;
    auto rnd = [&] {
        seed = seed * 1664525u + 1013904223u;
        return ((seed >> 8) & 0xffffff) / 16777216.0 - 0.5;
    };
    for (double angle : {0.0, 1e-9, 1e-7, 1e-3, 0.3, 1.0, 2.0, 3.0})
        for (int k = 0; k < 5; ++k) {
            V3<double> axis{rnd(), rnd(), rnd()};
            axis = scaled(1.0 / norm(axis), axis);
            const V3<double> w = scaled(angle, axis);
            std::array<double, 9> R{};
            const V3<double> e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
            for (int c = 0; c < 3; ++c) { // columns: the rotated basis vectors
                const V3<double> col = rotate_by(w, e[c]);
                R[c] = col.x;
                R[3 + c] = col.y;
                R[6 + c] = col.z;
            }
            const V3<double> back = rotation_vector(R);
            EXPECT_NEAR(back.x, w.x, 1e-12) << angle;
            EXPECT_NEAR(back.y, w.y, 1e-12) << angle;
            EXPECT_NEAR(back.z, w.z, 1e-12) << angle;
        }
}

// Switching the free set back and forth (planar <-> 3D at each out-of-plane check) reuses the
// previous layout: the same pattern and the same derivatives as a network that never switched.
TEST(Energies, SwitchingFreeSetsKeepsPatternAndDerivatives) {
    auto g = graph_of(test::mixed_grid_json());
    auto net = build_patch_model(g, Section{});
    test::randomize(*net, 5, 0.05);
    std::vector<char> all(net->dof_count(), 1), planar = all;
    for (std::size_t i = 0; i < planar.size(); ++i) {
        const DofKind k = net->kind(i);
        planar[i] = !(k == DofKind::Z || k == DofKind::Twist || k == DofKind::JointX ||
                      k == DofKind::JointY);
    }
    for (int c = 0; c < 3; ++c)
        all[c] = planar[c] = 0;
    std::vector<double> g1, h1, g2, h2;
    for (int round = 0; round < 3; ++round)
        for (const auto* mask : {&planar, &all}) {
            net->set_free(*mask);
            net->derivatives(g1, h1);
            auto other = build_patch_model(g, Section{});
            other->state() = net->state();
            other->set_free(*mask);
            other->derivatives(g2, h2);
            ASSERT_EQ(net->size(), other->size());
            ASSERT_EQ(net->pattern().col_start, other->pattern().col_start);
            ASSERT_EQ(net->pattern().row, other->pattern().row);
            ASSERT_EQ(g1, g2) << "round " << round;
            ASSERT_EQ(h1, h2) << "round " << round;
        }
}

TEST(Energies, RestStateHasZeroEnergyAndForce) {
    for (const char* json : {CIRCLE_AND_LINE, SQUARES}) {
        auto g = graph_of(json);
        auto net = build_patch_model(g, Section{});
        double e = net->energy_full(net->state());
        EXPECT_NEAR(e, 0.0, 1e-12);
        auto grad = net->gradient_full(net->state());
        double mx = 0;
        for (double v : grad)
            mx = std::max(mx, std::abs(v));
        EXPECT_LT(mx, 1e-8) << json;
    }
}

TEST(Energies, FiniteDifferencesMixedGrid) {
    auto g = graph_of(test::mixed_grid_json(3));
    auto net = build_patch_model(g, Section{});
    ASSERT_GT(net->slides().size(), 0u);
    ASSERT_GT(net->joints().size(), 0u);
    randomize(*net, 1, 1.0);
    // Dead loads on every position, so the External term is not identically zero.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = 0; i < net->dof_count(); ++i)
        if (net->kind(i) == DofKind::X || net->kind(i) == DofKind::Y || net->kind(i) == DofKind::Z)
            net->loads()[i] = 0.01 * u(rng);
    check_all_terms(*net);
}

TEST(Energies, EdgeEnergiesSumToTheElasticTerms) {
    // The per-edge split (simulate --vtp) loses nothing: over all edges it is the stretching,
    // bending/twisting and joint energy, on closed and open strands, sliding and fused.
    for (const char* json : {CIRCLE_AND_LINE, SQUARES}) {
        auto g = graph_of(json);
        auto net = build_patch_model(g, Section{});
        randomize(*net, 3, 1.0);
        const auto terms = net->energy_by_term(net->state());
        const double elastic = terms[static_cast<int>(Term::Stretch)] +
                               terms[static_cast<int>(Term::Bend)] +
                               terms[static_cast<int>(Term::Joint)];
        const auto per_edge = net->edge_energies();
        ASSERT_EQ(per_edge.size(), net->edge_count());
        double sum = 0;
        for (double e : per_edge) {
            EXPECT_GE(e, -1e-12);
            sum += e;
        }
        ASSERT_GT(elastic, 0);
        EXPECT_NEAR(sum, elastic, 1e-10 * elastic) << json;
    }
}

TEST(Energies, FiniteDifferencesCurvedAndSliding) {
    auto g = graph_of(CIRCLE_AND_LINE);
    auto net = build_patch_model(g, Section{});
    randomize(*net, 2, 1.0);
    check_all_terms(*net);
}

TEST(Energies, FiniteDifferencesSquaresWithCorners) {
    auto g = graph_of(SQUARES);
    auto net = build_patch_model(g, Section{});
    randomize(*net, 3, 1.0);
    check_all_terms(*net);
}

TEST(Energies, SlidingLimitActiveDerivatives) {
    // Push slides deep into the limit so the contact penalty is active.
    auto g = graph_of(test::mixed_grid_json(3, 3));
    ModelOptions o;
    o.sliding_gap_mm = 2.5;
    auto net = build_patch_model(g, Section{}, o);
    for (std::size_t s = 0; s < net->slides().size(); ++s)
        net->state()[net->dof_slide(static_cast<int>(s))] = 1.3;
    EXPECT_GT(net->energy_by_term(net->state())[static_cast<int>(Term::SlideLimit)], 0);
    check_derivatives(*net, 1u << static_cast<int>(Term::SlideLimit), "sliding limit");
}

// The energy tests' models: a patch with fused and sliding crossings (a mixed grid), circles
// with a bar, closed squares, and the mixed grid's periodic cell with its macro strain loaded
// along each of `thetas` (directions where the shear terms of the macro map do not vanish: at
// 0 degrees a sign error in them goes unseen). Each is built afresh for `f`.
void for_each_model(std::initializer_list<double> thetas,
                    const std::function<void(RodNetwork&, const char*)>& f) {
    auto g1 = graph_of(test::mixed_grid_json(3));
    f(*build_patch_model(g1, Section{}), "mixed grid");
    auto g2 = graph_of(CIRCLE_AND_LINE);
    f(*build_patch_model(g2, Section{}), "circles and a bar");
    auto g3 = graph_of(SQUARES);
    f(*build_patch_model(g3, Section{}), "squares");
    auto d = design::parse_design(test::mixed_grid_json(4), "cell.json");
    std::string why;
    auto cell = find_unit_cell(d, &why);
    ASSERT_TRUE(cell) << why;
    for (double theta : thetas) {
        auto pm = build_periodic_model(d, *cell, Section{}, ModelOptions{});
        pm.network->set_macro_direction(theta);
        f(*pm.network, ("periodic cell, theta " + std::to_string(theta)).c_str());
    }
}

// A gradient and sparse Hessian against a reference, entry by entry, to tol of the reference's
// largest entry (each separately).
void expect_same_derivatives(const std::vector<double>& g, const std::vector<double>& h,
                             const std::vector<double>& g_ref, const std::vector<double>& h_ref,
                             double tol, const char* what) {
    ASSERT_EQ(g.size(), g_ref.size()) << what;
    ASSERT_EQ(h.size(), h_ref.size()) << what;
    double gmax = 0, hmax = 0;
    for (double v : g_ref)
        gmax = std::max(gmax, std::abs(v));
    for (double v : h_ref)
        hmax = std::max(hmax, std::abs(v));
    for (std::size_t i = 0; i < g.size(); ++i)
        ASSERT_NEAR(g[i], g_ref[i], tol * gmax) << what << " gradient " << i;
    for (std::size_t i = 0; i < h.size(); ++i)
        ASSERT_NEAR(h[i], h_ref[i], tol * hmax) << what << " Hessian " << i;
}

// The planar kernels equal the 3D energies restricted to the plane: gradient and Hessian of a
// random planar state (sliding, fused, curved, periodic with macro strain) to 1e-9 relative.
TEST(Energies, PlanarKernelsEqualThe3DEnergiesInThePlane) {
    auto check = [](RodNetwork& net, const char* what) {
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> u(-1, 1);
        std::vector<char> free(net.dof_count(), 1);
        for (std::size_t i = 0; i < free.size(); ++i) {
            DofKind k = net.kind(i);
            if (k == DofKind::Z || k == DofKind::Twist || k == DofKind::JointX ||
                k == DofKind::JointY)
                free[i] = 0;
            else if (k == DofKind::X || k == DofKind::Y)
                net.state()[i] += 0.1 * u(rng);
            else if (k == DofKind::JointZ)
                net.state()[i] += 0.2 * u(rng);
            else if (k == DofKind::Slide)
                net.state()[i] += 0.3 * u(rng);
            else if (k == DofKind::Macro)
                net.state()[i] += 0.02 * u(rng);
        }
        net.set_free(free);
        std::vector<double> g2, h2, g3, h3;
        net.allow_planar_kernels(true);
        net.derivatives(g2, h2);
        double e2 = net.value();
        net.allow_planar_kernels(false);
        net.derivatives(g3, h3);
        double e3 = net.value();
        EXPECT_NEAR(e2, e3, 1e-10 * std::max(1.0, std::abs(e3))) << what;
        expect_same_derivatives(g2, h2, g3, h3, 1e-9, what);
    };
    for_each_model({0.0, 0.52, 1.1, 2.5}, check);
}

// The assembly's derivatives (closed forms by composition for the rod terms, jets on the
// sliding coordinates for the sliding terms, both mapped to the DoFs through the inputs' linear
// map) against the reference, jets seeded on every DoF: the same gradient and sparse Hessian,
// in 3D and planar states, with sliding coordinates, fused joints, closed strands and the
// macro strain of periodic cells.
TEST(Energies, FastDerivativesEqualTheDofJets) {
    auto compare = [](RodNetwork& net, bool planar, const char* what) {
        std::mt19937 rng(13);
        std::uniform_real_distribution<double> u(-1, 1);
        std::vector<char> free(net.dof_count(), 1);
        for (std::size_t i = 0; i < free.size(); ++i) {
            const DofKind k = net.kind(i);
            const bool out_of_plane = k == DofKind::Z || k == DofKind::Twist ||
                                      k == DofKind::JointX || k == DofKind::JointY;
            if (planar && out_of_plane)
                free[i] = 0;
            else if (k == DofKind::Macro)
                net.state()[i] += 0.02 * u(rng);
            else if (k == DofKind::Slide)
                net.state()[i] += 0.3 * u(rng);
            else
                net.state()[i] += 0.1 * u(rng);
            if (i % 17 == 5 && !(planar && out_of_plane))
                free[i] = 0; // some fixed DoFs inside stencils
        }
        net.set_free(free);
        std::vector<double> g_in, h_in, g_ref, h_ref;
        net.use_reference_derivatives(false);
        net.derivatives(g_in, h_in);
        net.use_reference_derivatives(true);
        net.derivatives(g_ref, h_ref);
        net.use_reference_derivatives(false);
        double gmax = 0;
        for (double v : g_ref)
            gmax = std::max(gmax, std::abs(v));
        ASSERT_GT(gmax, 0) << what;
        expect_same_derivatives(g_in, h_in, g_ref, h_ref, 1e-11, what);
    };
    for (bool planar : {false, true})
        for_each_model({0.0, 0.52, 2.5},
                       [&](RodNetwork& net, const char* what) { compare(net, planar, what); });
}

// A load path's gradient change, summed over the stencils that read a moving held DoF only,
// equals the change of the whole assembled gradient (to round-off of the whole gradient), for
// held DoFs of every kind moved (positions, twists, joint rotations, slides, the macro strain),
// and is zero where nothing moves.
TEST(Energies, GradientChangeOfTheMovingStencilsEqualsTheAssembledOne) {
    auto check = [](RodNetwork& net, const char* what) {
        std::mt19937 rng(29);
        std::uniform_real_distribution<double> u(-1, 1);
        std::vector<char> free(net.dof_count(), 1);
        std::vector<double> move(net.dof_count(), 0.0);
        for (std::size_t i = 0; i < free.size(); ++i) {
            net.state()[i] += (net.kind(i) == DofKind::Macro ? 0.02 : 0.1) * u(rng);
            if (i % 13 == 3) { // held, some of them moving
                free[i] = 0;
                if (i % 2 == 0)
                    move[i] = 1e-4 * u(rng);
            }
        }
        net.set_free(free);
        std::vector<double> g0, g1, h;
        net.derivatives(g0, h);
        EXPECT_EQ(net.gradient_change(std::vector<double>(net.dof_count(), 0.0)),
                  std::vector<double>(g0.size(), 0.0))
            << what;
        const std::vector<double> dg = net.gradient_change(move);
        const std::vector<double> q0 = net.state();
        for (std::size_t i = 0; i < move.size(); ++i)
            net.state()[i] += move[i];
        net.derivatives(g1, h);
        net.state() = q0;
        double gmax = 0, dmax = 0;
        for (std::size_t i = 0; i < g0.size(); ++i) {
            gmax = std::max(gmax, std::abs(g0[i]));
            dmax = std::max(dmax, std::abs(g1[i] - g0[i]));
        }
        ASSERT_GT(dmax, 1e-9 * gmax) << what << ": nothing moved";
        for (std::size_t i = 0; i < g0.size(); ++i)
            ASSERT_NEAR(dg[i], g1[i] - g0[i], 1e-12 * gmax) << what << " DoF " << i;
    };
    for_each_model({0.52}, check);
}

// An example's patch model in a 3D state off rest: every DoF moved at random (slides by up to
// 0.05, the rest by up to 0.02).
std::unique_ptr<RodNetwork> perturbed_example_model(const char* name, unsigned seed) {
    auto d = design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name);
    auto g = design::build_strand_graph(d);
    auto net = build_patch_model(g, Section{});
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = 0; i < net->dof_count(); ++i)
        net->state()[i] += (net->kind(i) == DofKind::Slide ? 0.05 : 0.02) * u(rng);
    return net;
}

// The energy is summed over chunks of stencils, one per thread (the line search and the
// predictors evaluate several per Newton iteration): the same total, term by term, on one
// thread and on two or three, to round-off, on models large enough to be split (a fused
// 20 x 20 grid and a sliding squares patch, 3D states).
TEST(Energies, EnergySummedByThreadsEqualsTheSerialSum) {
    for (const char* name : {"grid-fused-20x20.json", "squares-type3.json"}) {
        auto net = perturbed_example_model(name, 31);
        net->set_assembly_threads(1);
        const auto serial = net->energy_by_term(net->state());
        double total = 0;
        for (double e : serial)
            total += std::abs(e);
        ASSERT_GT(total, 0) << name;
        for (int threads : {2, 3}) {
            net->set_assembly_threads(threads);
            const auto split = net->energy_by_term(net->state());
            for (int t = 0; t < TERM_COUNT; ++t)
                EXPECT_NEAR(split[t], serial[t], 1e-13 * total)
                    << name << ", " << threads << " threads, term " << t;
            double sum = 0;
            for (double e : serial)
                sum += e;
            EXPECT_NEAR(net->value(), sum, 1e-13 * total) << name << ", " << threads;
        }
    }
}

// The same for the gradient and the Hessian: each thread assembles its blocks of stencils into
// its own buffers, summed after; on two or three threads the result is the serial one to
// round-off, entry by entry (every stencil counted once, whatever its block).
TEST(Energies, DerivativesAssembledByThreadsEqualTheSerialOnes) {
    for (const char* name : {"grid-fused-20x20.json", "squares-type3.json"}) {
        auto net = perturbed_example_model(name, 37);
        net->set_assembly_threads(1);
        std::vector<double> g1, h1;
        net->derivatives(g1, h1);
        ASSERT_GT(*std::max_element(h1.begin(), h1.end()), 0) << name;
        for (int threads : {2, 3}) {
            net->set_assembly_threads(threads);
            std::vector<double> gt, ht;
            net->derivatives(gt, ht);
            const std::string what = std::string(name) + ", " + std::to_string(threads);
            expect_same_derivatives(gt, ht, g1, h1, 1e-13, what.c_str());
        }
    }
}

// bench_sim's floor under the assembly: assembly_traffic adds 1 per stencil entry where
// derivatives() sums it, so each CSC slot holds the number of stencils' free DoF pairs that land
// on it, and each gradient entry the number of stencils that read its DoF (counted here from
// local_hessians' stencils and the pattern), on one and two threads, with some DoFs held.
TEST(Energies, AssemblyTrafficCountsTheStencilEntriesOfEverySlot) {
    auto net = perturbed_example_model("squares-type3.json", 41);
    std::vector<char> free = net->free_mask();
    for (std::size_t i = 0; i < free.size(); i += 7)
        free[i] = 0;
    net->set_free(free);
    std::vector<int> to_free(net->dof_count(), -1);
    for (std::size_t i = 0; i < net->size(); ++i)
        to_free[net->free_dof(i)] = static_cast<int>(i);
    const SparsePattern& p = net->pattern();
    auto slot = [&](int r, int c) {
        if (r > c)
            std::swap(r, c);
        const auto begin = p.row.begin() + p.col_start[c], end = p.row.begin() + p.col_start[c + 1];
        const auto it = std::lower_bound(begin, end, r);
        EXPECT_TRUE(it != end && *it == r) << "no slot for (" << r << ", " << c << ")";
        return static_cast<std::size_t>(it - p.row.begin());
    };
    std::vector<double> slots(p.row.size(), 0.0), reads(net->size(), 0.0);
    ASSERT_TRUE(net->local_hessians(free, [&](int n, const int* dof, const auto*, const double*) {
        for (int i = 0; i < n; ++i) {
            reads[to_free[dof[i]]] += 1;
            for (int j = 0; j <= i; ++j)
                slots[slot(to_free[dof[i]], to_free[dof[j]])] += 1;
        }
    }));
    double entries = 0;
    for (double c : slots)
        entries += c;
    ASSERT_GT(entries, 1.5 * static_cast<double>(p.row.size())); // slots shared by stencils
    for (int threads : {1, 2}) {
        net->set_assembly_threads(threads);
        std::vector<double> g, h;
        net->assembly_traffic(g, h);
        EXPECT_EQ(h, slots) << threads << " threads";
        EXPECT_EQ(g, reads) << threads << " threads";
    }
}

// At a planar state the energy is even in the out-of-plane DoFs (z, twists, joint rotations
// about in-plane axes), so the 3D Hessian has no block between them and the in-plane ones:
// simulate's out-of-plane check factorises the out-of-plane block alone. Checked on the dense
// Hessian of planar, stressed states with fused joints, sliding coordinates, closed rods and
// the macro strain of a periodic cell.
TEST(Energies, PlanarStatesDecoupleTheOutOfPlaneDofs) {
    auto check = [](RodNetwork& net, const char* what) {
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(-1, 1);
        auto out_of_plane = [&](std::size_t i) {
            const DofKind k = net.kind(i);
            return k == DofKind::Z || k == DofKind::Twist || k == DofKind::JointX ||
                   k == DofKind::JointY;
        };
        auto& q = net.state();
        for (std::size_t i = 0; i < q.size(); ++i)
            if (!out_of_plane(i))
                q[i] += (net.kind(i) == DofKind::Macro ? 0.02 : 0.1) * u(rng);
        net.update_frames();
        const auto h = net.hessian_full_dense(q);
        const std::size_t n = q.size();
        double hmax = 0, coupling = 0;
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = 0; j < n; ++j) {
                hmax = std::max(hmax, std::abs(h[i * n + j]));
                if (out_of_plane(i) != out_of_plane(j))
                    coupling = std::max(coupling, std::abs(h[i * n + j]));
            }
        EXPECT_GT(hmax, 0) << what;
        EXPECT_LE(coupling, 1e-12 * hmax) << what;
    };
    for_each_model({0.52}, check);
}

TEST(Energies, RigidMotionsGiveZeroGradient) {
    auto g = graph_of(test::mixed_grid_json(3));
    auto net = build_patch_model(g, Section{});
    randomize(*net, 4, 1.0);
    net->update_frames(); // rigid rotations are measured from refreshed frames
    const auto& q = net->state();
    auto grad = net->gradient_full(q, ~0u & ~(1u << static_cast<int>(Term::External)));
    // Translations.
    for (int axis = 0; axis < 3; ++axis) {
        double dot = 0;
        for (std::size_t i = 0; i < q.size(); ++i)
            if (static_cast<int>(net->kind(i)) == axis)
                dot += grad[i];
        EXPECT_NEAR(dot, 0.0, 1e-7) << "translation " << axis;
    }
    // Infinitesimal rotations about x, y, z: dx = w x x, joint increment w, twist w . t_edge.
    for (int axis = 0; axis < 3; ++axis) {
        double w[3] = {0, 0, 0};
        w[axis] = 1;
        double dot = 0;
        for (std::size_t node = 0; node < net->nodes().size(); ++node) {
            double x = q[3 * node], y = q[3 * node + 1], z = q[3 * node + 2];
            double v[3] = {w[1] * z - w[2] * y, w[2] * x - w[0] * z, w[0] * y - w[1] * x};
            for (int c = 0; c < 3; ++c)
                dot += grad[3 * node + c] * v[c];
        }
        for (std::size_t j = 0; j < net->joints().size(); ++j)
            for (int c = 0; c < 3; ++c)
                dot += grad[net->dof_joint(static_cast<int>(j)) + c] * w[c];
        int e = 0;
        for (const auto& rod : net->rods())
            for (std::size_t k = 0; k + 1 < rod.v.size(); ++k, ++e) {
                Vec3 a = net->vertex_position(rod.v[k]), b = net->vertex_position(rod.v[k + 1]);
                double t[3] = {b.x - a.x, b.y - a.y, b.z - a.z};
                double l = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
                dot += grad[net->dof_twist(e)] * (w[0] * t[0] + w[1] * t[1] + w[2] * t[2]) / l;
            }
        EXPECT_NEAR(dot, 0.0, 1e-6) << "rotation " << axis;
    }
}

} // namespace
} // namespace pdw::sim

namespace pdw::sim {
namespace {

// The free energy functions on their own: exact jet derivatives against central differences
// of the double evaluation, in the functions' own scalar inputs.
template <int N, class F> void check_free_function(F&& f, const std::array<double, N>& x0) {
    std::array<Jet<N>, N> v;
    for (int i = 0; i < N; ++i)
        v[i] = Jet<N>::variable(x0[i], i);
    Jet<N> r = f(v);
    auto value = [&](std::array<double, N> x) { return f(x); };
    for (int i = 0; i < N; ++i) {
        const double h = 1e-6;
        auto xp = x0, xm = x0;
        xp[i] += h;
        xm[i] -= h;
        double fd = (value(xp) - value(xm)) / (2 * h);
        EXPECT_NEAR(r.g[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "gradient " << i;
        for (int j = 0; j <= i; ++j) {
            auto xpp = x0, xpm = x0, xmp = x0, xmm = x0;
            xpp[i] += h, xpp[j] += h;
            xpm[i] += h, xpm[j] -= h;
            xmp[i] -= h, xmp[j] += h;
            xmm[i] -= h, xmm[j] -= h;
            double fdh = (value(xpp) - value(xpm) - value(xmp) + value(xmm)) / (4 * h * h);
            EXPECT_NEAR(r.h[i * (i + 1) / 2 + j], fdh, 2e-3 * std::max(1.0, std::abs(fdh)))
                << "Hessian " << i << ", " << j;
        }
    }
}

// Value, gradient and Hessian of a hand-derived jet against the reference jet: 1e-12 of the
// value, 1e-11 of the largest gradient and Hessian entries.
template <int N> void expect_same_jet(const Jet<N>& hand, const Jet<N>& ref, const char* what) {
    double gs = 0, hs = 0;
    for (double x : ref.g)
        gs = std::max(gs, std::abs(x));
    for (double x : ref.h)
        hs = std::max(hs, std::abs(x));
    EXPECT_NEAR(hand.v, ref.v, 1e-12 * std::max(1.0, std::abs(ref.v))) << what;
    for (int i = 0; i < N; ++i)
        EXPECT_NEAR(hand.g[i], ref.g[i], 1e-11 * gs) << what << ": gradient " << i;
    for (int t = 0; t < N * (N + 1) / 2; ++t)
        EXPECT_NEAR(hand.h[t], ref.h[t], 1e-11 * hs) << what << ": Hessian entry " << t;
}

// The bending-twisting energy of the seven frame dot products: its hand-written derivatives
// (the assembly's) against the jets (the reference), at random dot products; and the jets
// against the energy of the frames themselves.
TEST(FreeEnergies, BendTwistOfFrameDotsByHandEqualsJets) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int trial = 0; trial < 50; ++trial) {
        double D[7];
        D[0] = 0.6 + 0.35 * u(rng); // tangents within ~65 degrees
        for (int k = 1; k < 7; ++k)
            D[k] = 0.6 * u(rng);
        D[5] = 0.7 + 0.25 * u(rng);
        const double k10 = 0.1 * u(rng), k20 = 0.1 * u(rng), tw0 = 0.2 * u(rng);
        const double lbar = 0.5 + 0.2 * u(rng), scale = 1.3;
        std::array<Jet<7>, 7> v;
        for (int k = 0; k < 7; ++k)
            v[k] = Jet<7>::variable(D[k], k);
        const Jet<7> ref =
            scale * bend_twist_of_dots(v.data(), k10, k20, tw0, lbar, 10.7, 4.2, 7.7);
        const Jet<7> hand =
            bend_twist_of_dots_derivatives(D, k10, k20, tw0, lbar, 10.7, 4.2, 7.7, scale);
        expect_same_jet(hand, ref, "dots");
        // With the rest state as variables too (where a slide moves it).
        std::array<Jet<11>, 11> w;
        const double all[11] = {D[0], D[1], D[2], D[3], D[4], D[5], D[6], k10, k20, tw0, lbar};
        for (int k = 0; k < 11; ++k)
            w[k] = Jet<11>::variable(all[k], k);
        const Jet<11> ref11 =
            scale * bend_twist_of_dots(w.data(), w[7], w[8], w[9], w[10], 10.7, 4.2, 7.7);
        const Jet<11> hand11 = bend_twist_of_dots_rest_derivatives(all, 10.7, 4.2, 7.7, scale);
        expect_same_jet(hand11, ref11, "dots and rest state");
    }
    // The dot-product form is the frames' energy.
    V3<double> ta{0.8, 0.6, 0}, tb{0.6, 0.7, 0.3836};
    const double nb = norm(tb);
    tb = scaled(1 / nb, tb);
    V3<double> z{0, 0, 1};
    Frame<double> fa{ta, transport_const(z, V3<double>{1, 0, 0}, ta)};
    Frame<double> fb{tb, scaled(std::cos(0.3), transport_const(z, ta, tb)) +
                             scaled(std::sin(0.3), cross(tb, transport_const(z, ta, tb)))};
    const V3<double> m2a = cross(fa.t, fa.m1), m2b = cross(fb.t, fb.m1);
    const double D[7] = {dot(fa.t, fb.t), dot(fa.m1, fb.t),  dot(fa.t, fb.m1), dot(m2a, fb.t),
                         dot(fa.t, m2b),  dot(fa.m1, fb.m1), dot(fa.m1, m2b)};
    const double e_frames =
        bend_twist_energy(fa, fb, 0.05, -0.1, 0.02, 0.6, RodStiffness{10.7, 4.2, 7.7});
    EXPECT_NEAR(bend_twist_of_dots(D, 0.05, -0.1, 0.02, 0.6, 10.7, 4.2, 7.7), e_frames,
                1e-12 * std::max(1.0, e_frames));
}

// Every component of two frames' jets (expect_same_jet).
template <int N> void expect_same_frame(const FrameJets<N>& hand, const FrameJets<N>& ref) {
    const V3<Jet<N>>* r[3] = {&ref.t, &ref.m1, &ref.m2};
    const V3<Jet<N>>* h[3] = {&hand.t, &hand.m1, &hand.m2};
    const char* names[3] = {"t", "m1", "m2"};
    for (int v = 0; v < 3; ++v) {
        expect_same_jet(h[v]->x, r[v]->x, names[v]);
        expect_same_jet(h[v]->y, r[v]->y, names[v]);
        expect_same_jet(h[v]->z, r[v]->z, names[v]);
    }
}

// A random unit vector and a random unit vector normal to it.
void random_frame(std::mt19937& rng, V3<double>& t, V3<double>& d1) {
    std::uniform_real_distribution<double> u(-1, 1);
    t = {u(rng), u(rng), u(rng)};
    t = scaled(1 / norm(t), t);
    V3<double> w{u(rng), u(rng), u(rng)};
    d1 = cross(t, w);
    d1 = scaled(1 / norm(d1), d1);
}

// edge_frame_jets (the assembly's) against the jets of material_frame (the reference) for one
// edge vector, reference frame and twist; returns the former.
FrameJets<4> expect_edge_frame_by_hand(const double* e, const V3<double>& ref_t,
                                       const V3<double>& ref_d1, double theta) {
    using J = Jet<4>;
    const V3<J> zero{J(0.0), J(0.0), J(0.0)};
    const V3<J> b{J::variable(e[0], 0), J::variable(e[1], 1), J::variable(e[2], 2)};
    const FrameJets<4> ref =
        frame_jets(material_frame(zero, b, ref_t, ref_d1, J::variable(theta, 3)));
    const FrameJets<4> hand = edge_frame_jets(e, ref_t, ref_d1, theta);
    expect_same_frame(hand, ref);
    return hand;
}

// An edge's material frame by hand (the assembly's) against the jets of material_frame (the
// reference), for edges of random lengths and directions, twisted up to 3 rad, transported
// from random reference frames within ~80 degrees of their tangents.
TEST(FreeEnergies, EdgeFrameByHandEqualsJets) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int trial = 0; trial < 50; ++trial) {
        V3<double> ref_t, ref_d1;
        random_frame(rng, ref_t, ref_d1);
        V3<double> dir{u(rng), u(rng), u(rng)};
        dir = scaled(1 / norm(dir), dir);
        if (dot(dir, ref_t) < 0.2)
            dir = scaled(0.5, dir + ref_t);
        const double len = 0.6 + 0.25 * u(rng);
        const double e[3] = {len * dir.x, len * dir.y, len * dir.z};
        expect_edge_frame_by_hand(e, ref_t, ref_d1, 3 * u(rng));
    }
}

// The same where the reference tangent is the edge's own (as update_frames leaves it, where
// Newton assembles): edge_frame_jets' aligned closed form against material_frame's jets.
TEST(FreeEnergies, EdgeFrameAtItsReferenceTangentByHandEqualsJets) {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(-1, 1);
    int aligned = 0;
    for (int trial = 0; trial < 50; ++trial) {
        V3<double> t, ref_d1;
        random_frame(rng, t, ref_d1);
        const double len = 0.6 + 0.25 * u(rng);
        const double e[3] = {len * t.x, len * t.y, len * t.z};
        // The tangent as edge_frame_jets divides it out, so the closed form applies.
        const double l = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        const V3<double> ref_t{e[0] / l, e[1] / l, e[2] / l};
        ref_d1 = ref_d1 - scaled(dot(ref_d1, ref_t), ref_t);
        ref_d1 = scaled(1 / norm(ref_d1), ref_d1);
        const FrameJets<4> hand = expect_edge_frame_by_hand(e, ref_t, ref_d1, 3 * u(rng));
        aligned += ref_t.x == hand.t.x.v && ref_t.y == hand.t.y.v && ref_t.z == hand.t.z.v;
    }
    EXPECT_EQ(aligned, 50) << "the reference tangent is not the one edge_frame_jets computes";
}

// A joint's frame at zero rotation by hand (where Newton assembles) against rotate_by's jets,
// for random frames; away from zero both are rotate_by's.
TEST(FreeEnergies, JointFrameAtZeroRotationByHandEqualsJets) {
    std::mt19937 rng(17);
    for (int trial = 0; trial < 20; ++trial) {
        V3<double> t, m1;
        random_frame(rng, t, m1);
        using J = Jet<3>;
        const V3<J> w{J::variable(0.0, 0), J::variable(0.0, 1), J::variable(0.0, 2)};
        const FrameJets<3> ref = frame_jets(Frame<J>{rotate_by(w, t), rotate_by(w, m1)});
        const FrameJets<3> hand = joint_frame_jets(t, m1, V3<double>{0, 0, 0});
        expect_same_frame(hand, ref);
    }
}

// The bending-twisting energy composed with the two frames directly (the assembly's) against
// the seven dot products as intermediates (frame_dots and compose<7>): for two edges' frames
// and for an edge's frame with a joint's (3 inputs, either order), the frames' inputs
// interleaved in the stencil's input numbering.
TEST(FreeEnergies, BendTwistOfFramesEqualsTheComposedDots) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    auto edge = [&](V3<double> ref_t, V3<double> ref_d1) {
        const V3<double> p{u(rng), u(rng), u(rng)};
        const V3<double> d = scaled(0.5, ref_t + scaled(0.3, p));
        const double e[3] = {d.x, d.y, d.z};
        return edge_frame_jets(e, ref_t, ref_d1, 0.5 * u(rng));
    };
    auto joint = [&](V3<double> t, V3<double> m1) {
        using J = Jet<3>;
        const V3<J> w{J::variable(0.1 * u(rng), 0), J::variable(0.1 * u(rng), 1),
                      J::variable(0.1 * u(rng), 2)};
        return frame_jets(Frame<J>{rotate_by(w, t), rotate_by(w, m1)});
    };
    auto check = [&](const auto& fa, const int* ia, const auto& fb, const int* ib, int n,
                     const char* what) {
        const V3<double> at = value_of(fa.t), a1 = value_of(fa.m1), a2 = value_of(fa.m2);
        const V3<double> bt = value_of(fb.t), b1 = value_of(fb.m1), b2 = value_of(fb.m2);
        const double dv[7] = {dot(at, bt), dot(a1, bt), dot(at, b1), dot(a2, bt),
                              dot(at, b2), dot(a1, b1), dot(a1, b2)};
        const Jet<7> F =
            bend_twist_of_dots_derivatives(dv, 0.05, -0.1, 0.02, 0.6, 10.7, 4.2, 7.7, 1.3);
        Partial D[7];
        frame_dots(fa, ia, fb, ib, D);
        double g_ref[8] = {}, h_ref[36] = {}, g[8] = {}, h[36] = {};
        compose<7>(F, D, g_ref, h_ref);
        bend_twist_of_frames(F, fa, ia, fb, ib, g, h);
        double gs = 0, hs = 0;
        for (int i = 0; i < n; ++i)
            gs = std::max(gs, std::abs(g_ref[i]));
        for (int t = 0; t < n * (n + 1) / 2; ++t)
            hs = std::max(hs, std::abs(h_ref[t]));
        ASSERT_GT(hs, 0) << what;
        for (int i = 0; i < n; ++i)
            EXPECT_NEAR(g[i], g_ref[i], 1e-12 * gs) << what << ": gradient " << i;
        for (int t = 0; t < n * (n + 1) / 2; ++t)
            EXPECT_NEAR(h[t], h_ref[t], 1e-12 * hs) << what << ": Hessian entry " << t;
    };
    for (int trial = 0; trial < 20; ++trial) {
        V3<double> ta, da, tb, db;
        random_frame(rng, ta, da);
        // The second edge's reference frame within ~40 degrees of the first.
        tb = ta + scaled(0.6, V3<double>{u(rng), u(rng), u(rng)});
        tb = scaled(1 / norm(tb), tb);
        db = cross(tb, V3<double>{u(rng), u(rng), u(rng)});
        db = scaled(1 / norm(db), db);
        const FrameJets<4> a = edge(ta, da), b = edge(tb, db);
        const int ia[4] = {0, 2, 4, 6}, ib[4] = {7, 5, 3, 1};
        check(a, ia, b, ib, 8, "two edges");
        const FrameJets<3> j = joint(value_of(a.t), value_of(a.m1));
        const int ij[3] = {5, 0, 3}, ie[4] = {1, 6, 2, 4};
        check(a, ie, j, ij, 7, "edge then joint");
        check(j, ij, a, ie, 7, "joint then edge");
    }
}

TEST(FreeEnergies, DerivativesMatchFiniteDifferences) {
    check_free_function<2>([](const auto& x) { return stretch_energy(x[0], x[1], 687.0); },
                           {1.07, 0.98});
    check_free_function<4>(
        [](const auto& x) {
            return planar_bend_energy(planar_curvature(x[0], x[1], x[2], x[3]), 0.1 + 0 * x[0],
                                      0.5 + 0 * x[0], 10.7);
        },
        {0.96, 0.28, 0.8, 0.6});
    check_free_function<1>([](const auto& x) { return sliding_limit_energy(x[0], 0.5, 687.0); },
                           {0.31});
    check_free_function<1>([](const auto& x) { return sliding_regularizer_energy(x[0], 1e-4); },
                           {1.7});
    // Bending and twisting between two material frames built from positions and twists.
    check_free_function<8>(
        [](const auto& x) {
            using T = std::decay_t<decltype(x[0])>;
            V3<T> a{T(0.0), T(0.0), T(0.0)}, b{x[0], x[1], x[2]}, c{x[3], x[4], x[5]};
            V3<double> rt{1, 0, 0}, rd{0, 0, 1}, rt2{0.8, 0.6, 0}, rd2{0, 0, 1};
            Frame<T> fa = material_frame(a, b, rt, rd, x[6]);
            Frame<T> fb = material_frame(b, c, rt2, rd2, x[7]);
            return bend_twist_energy(fa, fb, T(0.01), T(-0.2), T(0.05), T(0.5),
                                     RodStiffness{10.7, 10.7, 7.7});
        },
        {1.0, 0.05, 0.02, 1.8, 0.62, -0.03, 0.1, -0.2});
}

} // namespace
} // namespace pdw::sim

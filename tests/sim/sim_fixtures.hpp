#pragma once
// Small designs and models for the simulator tests.

#include "design/design.hpp"
#include "design/strand_graph.hpp"
#include "sim/build.hpp"
#include "sim/homogenize.hpp"
#include "sim/network.hpp"
#include "sim/simulate.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <memory>
#include <random>
#include <string>

namespace pdw::sim::test {

/// Plain Newton for comparisons: full steps, no regularisation, no line search, no step
/// halving.
inline SimulationOptions plain_newton() {
    SimulationOptions o;
    o.newton.naive = true;
    o.max_step_halvings = 0;
    return o;
}

/// E (N/mm) of the sample at theta (degrees); a test failure when there is none.
inline double at(const HomogenizationResult& r, double theta) {
    for (const auto& s : r.samples)
        if (std::abs(s.theta_deg - theta) < 1e-9)
            return s.e_n_per_mm;
    ADD_FAILURE() << "no sample at " << theta;
    return 0;
}

inline design::StrandGraph graph_of(const std::string& json) {
    return design::build_strand_graph(design::parse_design(json, "test.json"));
}

/// A 2 x 2 grid cell assignment: fused, sliding (both sliders) and fused again.
inline std::string mixed_grid_json(int n = 3, double pitch = 4) {
    return R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": )" +
           std::to_string(n) + R"(, "columns": )" + std::to_string(n) + R"(, "pitch_mm": )" +
           std::to_string(pitch) +
           R"(, "overhang_mm": 2, "connections": {"cell": {"types": [["F", "H"], ["V", "F"]]}}}]})";
}

inline void randomize(RodNetwork& net, unsigned seed, double amp) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    auto& q = net.state();
    for (std::size_t i = 0; i < q.size(); ++i) {
        switch (net.kind(i)) {
        case DofKind::X:
        case DofKind::Y:
        case DofKind::Z:
            q[i] += amp * 0.1 * u(rng);
            break;
        case DofKind::Twist:
            q[i] += amp * 0.3 * u(rng);
            break;
        case DofKind::JointX:
        case DofKind::JointY:
        case DofKind::JointZ:
            q[i] += amp * 0.2 * u(rng);
            break;
        case DofKind::Slide:
            q[i] += amp * 0.3 * u(rng);
            break;
        case DofKind::Macro:
            q[i] += amp * 0.02 * u(rng);
            break;
        }
    }
}

// Checks gradient (vs energy differences) and Hessian (vs gradient differences) on a sample
// of DoFs, for one term mask.
inline void check_derivatives(RodNetwork& net, unsigned mask, const char* what) {
    std::vector<double> q = net.state();
    std::vector<double> g = net.gradient_full(q, mask);
    std::vector<double> H = net.hessian_full_dense(q, mask);
    const std::size_t n = q.size();
    // Tolerances relative to this term's own scale (its largest gradient and Hessian entries),
    // not to max(1, |value|), under which a small term such as the regulariser could not fail.
    double gscale = 0, hscale = 0;
    for (double v : g)
        gscale = std::max(gscale, std::abs(v));
    for (double v : H)
        hscale = std::max(hscale, std::abs(v));
    std::mt19937 rng(7);
    int checked = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (n > 120 && rng() % (n / 120) != 0)
            continue;
        double h =
            net.kind(i) == DofKind::X || net.kind(i) == DofKind::Y || net.kind(i) == DofKind::Z
                ? 1e-5
                : 1e-6;
        std::vector<double> qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        double fd = (net.energy_full(qp, mask) - net.energy_full(qm, mask)) / (2 * h);
        double scale = std::max(std::abs(g[i]), 1e-3 * gscale) + 1e-300;
        EXPECT_NEAR(g[i], fd, 2e-5 * scale) << what << ": gradient, DoF " << i;
        std::vector<double> gp = net.gradient_full(qp, mask), gm = net.gradient_full(qm, mask);
        for (std::size_t j = 0; j < n; ++j) {
            double fdh = (gp[j] - gm[j]) / (2 * h);
            double sc = std::max(std::abs(H[j * n + i]), 1e-3 * hscale) + 1e-300;
            ASSERT_NEAR(H[j * n + i], fdh, 2e-4 * sc)
                << what << ": Hessian (" << j << ", " << i << ")";
        }
        ++checked;
    }
    EXPECT_GT(checked, 10);
}

} // namespace pdw::sim::test

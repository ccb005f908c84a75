#include "sim/continuation.hpp"

#include "sim/newton.hpp"
#include "sim/rod_math.hpp"

#include <array>
#include <cmath>
#include <vector>

namespace pdw::sim {

void predict_secant(RodNetwork& net, const RodNetwork::Snapshot& prev, double f) {
    auto& q = net.state();
    const auto& free = net.free_mask();
    if (prev.q.size() != q.size())
        return;
    for (std::size_t i = 0; i < q.size(); ++i) {
        const DofKind k = net.kind(i);
        if (free[i] && k != DofKind::JointX && k != DofKind::JointY && k != DofKind::JointZ)
            q[i] += f * (q[i] - prev.q[i]);
    }
    const auto& joints = net.joints();
    if (prev.joints.size() != joints.size())
        return;
    for (std::size_t j = 0; j < joints.size(); ++j) {
        const auto jd = static_cast<std::size_t>(net.dof_joint(static_cast<int>(j)));
        // The last step's rotation R_now R_prev^T as a rotation vector.
        const auto& a = joints[j].rotation;
        const auto& b = prev.joints[j].rotation;
        std::array<double, 9> inc{};
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 3; ++k)
                    inc[3 * r + c] += a[3 * r + k] * b[3 * c + k];
        const V3<double> w = rotation_vector(inc);
        if (norm(w) > 1)
            continue;
        const double wc[3] = {w.x, w.y, w.z};
        for (std::size_t c = 0; c < 3; ++c)
            if (free[jd + c])
                q[jd + c] = f * wc[c];
    }
}

bool tangent_step(RodNetwork& net, NewtonSolver& solver, LinearSolverKind kind,
                  const std::function<void(double)>& load_at, double lam, double next,
                  std::vector<double>& dq) {
    // Over 1e-3 of the step the difference was not linear enough: the tangent left the strand
    // tails beyond a moved clamp 6.8e-3 mm short of its motion (0.3 mm per step on the 20 x 20
    // pull), and every step's first iteration ended with their residual (2e-3 N there, 0.08 N
    // on the 50 x 50). The shortfall scales with the difference's step (6.8e-5 mm over 1e-5,
    // 1e-6 mm over 1e-7) and round-off does not show down to 1e-7: the same iterations.
    const double eps = 1e-6 * (next - lam);
    load_at(lam + eps);
    const std::vector<double> q1 = net.state(), l1 = net.loads();
    load_at(lam);
    std::vector<double> move(q1.size());
    for (std::size_t i = 0; i < move.size(); ++i)
        move[i] = q1[i] - net.state()[i];
    // Only the stencils that read a moving DoF change their gradient; the dead loads' change
    // is exact.
    const std::vector<double> dg = net.gradient_change(move);
    std::vector<double> b(dg.size());
    for (std::size_t i = 0; i < b.size(); ++i) {
        const std::size_t full = net.free_dof(i);
        b[i] = -(dg[i] - (l1[full] - net.loads()[full])) * (next - lam) / eps;
    }
    bool solved = solver.solve_at_solution(net, b, dq);
    if (!solved) {
        std::vector<double> g, h;
        net.derivatives(g, h);
        solved = solver.solve_linear(net, kind, h, b, dq);
    }
    load_at(next);
    return solved;
}

const char* to_string(Predictor p) {
    switch (p) {
    case Predictor::Secant:
        return "secant";
    case Predictor::Tangent:
        return "tangent";
    case Predictor::Combined:
        return "tangent+secant";
    case Predictor::None:
        break;
    }
    return "none";
}

bool plane_minimum(const std::array<double, 6>& e, double& a, double& b) {
    for (double v : e)
        if (!std::isfinite(v))
            return false;
    // E(a, b) = c + p a + q b + (A a^2 + 2 B a b + C b^2) / 2 through the six samples.
    const double c = e[0];
    const double A = e[3] - 2 * e[1] + c, C = e[4] - 2 * e[2] + c;
    const double p = e[1] - c - A / 2, q = e[2] - c - C / 2;
    const double B = e[5] - e[1] - e[2] + c;
    const double det = A * C - B * B;
    if (!(A > 0) || !(det > 0))
        return false;
    a = (-p * C + q * B) / det;
    b = (-q * A + p * B) / det;
    return std::isfinite(a) && std::isfinite(b);
}

Predictor predict_step(RodNetwork& net, const RodNetwork::Snapshot* prev, double f,
                       NewtonSolver* solver, LinearSolverKind kind,
                       const std::function<void(double)>& load_at, double lam, double next,
                       bool combine) {
    std::vector<double> x, dq;
    net.get(x);
    const bool tangent = solver && tangent_step(net, *solver, kind, load_at, lam, next, dq);
    load_at(next);
    if (tangent)
        for (std::size_t i = 0; i < x.size(); ++i)
            dq[i] += x[i]; // the tangent's state
    const double e_tangent = tangent ? net.value_at(dq) : NAN;
    if (!prev) {
        if (!(e_tangent < net.value()))
            return Predictor::None;
        net.set(dq); // every free DoF, the joints' increments included
        return Predictor::Tangent;
    }
    predict_secant(net, *prev, f);
    const double e_secant = net.value();
    if (tangent && combine) {
        // The plane through the start x spanned by the two predictions' increments dt and ds:
        // the samples at (a, b) = (0, 0), (1, 0), (0, 1), (2, 0), (0, 2), (1, 1) of
        // x + a dt + b ds (the first the start with only the held DoFs moved).
        std::vector<double> xs, trial(x.size());
        net.get(xs);
        auto energy_at = [&](double a, double b) {
            for (std::size_t i = 0; i < x.size(); ++i)
                trial[i] = x[i] + a * (dq[i] - x[i]) + b * (xs[i] - x[i]);
            return net.value_at(trial);
        };
        const std::array<double, 6> e = {energy_at(0, 0), e_tangent,       e_secant,
                                         energy_at(2, 0), energy_at(0, 2), energy_at(1, 1)};
        double a = 0, b = 0;
        // Taken where it improves on the better prediction by 1 % of the two's difference:
        // below that the fit (its samples reach twice the step) cannot tell it is better, and
        // on the planar steps, where the tangent is accurate, such a start cost an iteration.
        if (plane_minimum(e, a, b) && std::abs(a) <= 4 && std::abs(b) <= 4 &&
            energy_at(a, b) <
                std::min(e_tangent, e_secant) - 0.01 * std::abs(e_secant - e_tangent)) {
            net.set(trial);
            return Predictor::Combined;
        }
    }
    if (!(e_tangent < e_secant))
        return Predictor::Secant;
    net.set(dq);
    return Predictor::Tangent;
}

} // namespace pdw::sim

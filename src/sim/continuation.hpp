#pragma once
// Predictors for the next step along a load path (simulate's load steps, preview's strain
// steps), from the converged state of the last: the secant through the last two converged
// states, the tangent of the path, and the lowest point of the plane the two span.
#include "sim/network.hpp"

#include <array>
#include <functional>

namespace pdw::sim {

class NewtonSolver;
enum class LinearSolverKind;

/// The secant predictor: every free DoF but the joints' moved by f times its change since
/// `prev` (f: the next step over the last one), and each fused joint's frame turned by f times
/// its rotation since `prev` (as the joint's increment; none where that rotation exceeds 1 rad).
/// Without the joints the predicted strands turn while the joint frames stay: at the 20 x 20
/// pull's 3D steps the prediction's energy was 10x the equilibrium's.
void predict_secant(RodNetwork& net, const RodNetwork::Snapshot& prev, double f);

/// The tangent of the path over the step from the converged state at load parameter `lam` to
/// `next`: dq = -H^-1 dg/dlam (next - lam) over the free DoFs; `load_at(l)` sets the load
/// parameter (held DoFs, dead loads, macro strain) to l. dg/dlam: the dead loads' change, and
/// a difference of gradients over 1e-6 of the step of only the stencils that read a DoF the
/// load moves (RodNetwork::gradient_change). Where `solver` last converged at this very state,
/// its factorisation of H there is reused (one solve); otherwise H is assembled and
/// factorised. False where H is not positive definite. Leaves the load at `next`.
bool tangent_step(RodNetwork& net, NewtonSolver& solver, LinearSolverKind kind,
                  const std::function<void(double)>& load_at, double lam, double next,
                  std::vector<double>& dq);

enum class Predictor { None, Secant, Tangent, Combined };
const char* to_string(Predictor p);

/// The minimum (a, b) of the quadratic E(a, b) through the six energies `e` sampled at
/// (a, b) = (0, 0), (1, 0), (0, 1), (2, 0), (0, 2), (1, 1). False where that quadratic has
/// no minimum (not positive definite) or a sample is not finite.
bool plane_minimum(const std::array<double, 6>& e, double& a, double& b);

/// The start of the load step from `lam` to `next` (the net at its converged state at `lam`):
/// - with `prev` (the converged state before, at the load parameter that makes `f` the next
///   step over the last), the secant; with `solver`, the tangent (tangent_step);
/// - with both, whichever has the lower energy at `next` (on the pulls' buckled 3D steps the
///   tangent, whose soft modes the secant misses: 58 -> 48 iterations on the 20 x 20 pull);
/// - with both and `combine`, the lowest point of the plane through the start spanned by
///   their increments, where it is lower than either by 1 % of their difference: the minimum
///   of the quadratic through the energies at six points of the plane (plane_minimum; five
///   more energies). On the pulls' buckled steps it lies near tangent + 0.8 (tangent -
///   secant), a damped second-order extrapolation: 20 x 20 pull 35 -> 32 iterations, 50 x 50
///   59 -> 56, 100 x 100 200 -> 191;
/// - with the tangent alone, the tangent where it lowers the energy at `next` against the
///   unpredicted start (a path too curved for the tangent gives none).
/// Leaves the load at `next`; returns what moved the state.
Predictor predict_step(RodNetwork& net, const RodNetwork::Snapshot* prev, double f,
                       NewtonSolver* solver, LinearSolverKind kind,
                       const std::function<void(double)>& load_at, double lam, double next,
                       bool combine = true);

} // namespace pdw::sim

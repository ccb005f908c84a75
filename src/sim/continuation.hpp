#pragma once
// Predictors for the next step along a load path (simulate's load steps, preview's strain
// steps), from the converged state of the last: the secant through the last two converged
// states, and the tangent of the path for a step that has no secant (the first of a run).
#include "sim/network.hpp"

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

/// The tangent predictor of the step from the converged state at load parameter `lam` to
/// `next`: dq/dlam = -H^-1 dg/dlam over the free DoFs, dg/dlam by a difference of gradients
/// over 1e-3 of the step; `load_at(l)` sets the load parameter (held DoFs, dead loads, macro
/// strain) to l. Kept only where it lowers the energy at `next` against the unpredicted start (a
/// Hessian that is not positive definite, or a path too curved for the tangent, gives none).
/// Leaves the load at `next`; true when the state was moved.
bool predict_tangent(RodNetwork& net, NewtonSolver& solver, LinearSolverKind kind,
                     const std::function<void(double)>& load_at, double lam, double next);

} // namespace pdw::sim

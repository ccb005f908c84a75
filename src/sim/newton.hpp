#pragma once
// Static equilibrium by Newton's method: sparse Cholesky (CHOLMOD, symbolic analysis reused),
// dynamic regularisation with a lumped scale, backtracking (Armijo) line search, convergence
// only at a positive-definite Hessian. Non-convergence is a report, not an exception.

#include "sim/linear_solver.hpp"
#include "sim/objective.hpp"

#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace pdw::sim {

/// A bound on the total work of one run (all load steps, all directions of a sweep): Newton
/// iterations over every solve that shares it, and an optional wall-clock limit. Every solve
/// that is handed one stops with a report when it is spent.
struct WorkBudget {
    long max_iterations = 20000;
    double max_seconds = 0; ///< 0: no wall-clock limit
    long used = 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    /// Non-empty when the budget is spent: what ran out, for the report.
    std::string exhausted() const;
};

struct Stability;

struct NewtonOptions {
    int max_iterations = 300;
    double force_tolerance_n = 1e-7; ///< residual (N) at which equilibrium is reached
    double armijo = 1e-4;
    int max_halvings = 40;
    double mu_min = 1e-10, mu_max = 1e6; ///< regularisation tau (relative to the lumped scale)
    bool require_positive_definite = true;
    int max_perturbations = 20; ///< saddles left along negative curvature (else perturbed)
    double perturbation = 1e-6; ///< mm
    /// The negative-curvature step at a saddle follows the buckled branch to second order
    /// (the mode plus the in-plane field its deflection drives, from one difference of
    /// gradients and one solve) instead of the mode alone: fewer iterations on the buckled
    /// branch (the 20 x 20 pull's buckling step 16 -> 5). On for simulate's load steps; off
    /// by default (the preview's branches were validated with the mode alone).
    bool second_order_escape = false;
    bool naive = false; ///< plain Newton (full steps, no regularisation): for comparisons
    /// The strategies on top of Newton's step, each switchable for the study of where methods
    /// fail (docs/simulation.md): backtracking line search (off: full steps), dynamic
    /// regularisation where the Hessian is not positive definite (off: stop there), and
    /// max_perturbations negative-curvature steps at saddles (0: stop there). naive: all off.
    bool line_search = true;
    bool regularize = true;
    LinearSolverKind linear_solver = LinearSolverKind::CholmodSimplicial;
    /// Smallest eigenvalue of the pencil (H, D) (D the lumped scale) still taken for a neutral
    /// mode rather than an instability. Physical negative eigenvalues just past a buckling load
    /// are ~1e-12 at 2000 edges per strand; round-off in the Rayleigh quotient is ~1e-16.
    double neutral_eigenvalue = 1e-14;
    WorkBudget* budget = nullptr; ///< shared across solves of one run; none: max_iterations only
    /// Shared across the solves of one load path (simulate's steps): the rung k of the shift
    /// mu_min * 10^k at which the last regularised Hessian factorised (-1: none yet), where the
    /// next search for the lowest rung starts (NewtonSolver::solve). The rung found is the
    /// same as without it; the factorisations fewer where it changes little. None: each solve
    /// starts from what it found itself (the preview's directions, whatever thread ran which
    /// before: the counts stay independent of the threads).
    int* regularisation_memory = nullptr;
    /// Chord steps, where one factorisation costs more than this many floating-point
    /// operations per Hessian entry (CHOLMOD's count for the ordering in use; an assembly costs
    /// about the same per entry at every size, the factorisation more the larger the patch):
    /// an iteration close to convergence solves with the previous iteration's factor instead
    /// of factorising again where the last step's contraction predicts the step lands below
    /// half the tolerance, or where the last chord step contracted the residual 10x or more.
    /// A chord step that finds no decrease is taken again with a fresh factor; convergence is
    /// still only declared at a factorised, positive-definite Hessian. Infinity: never. On for
    /// simulate from 100 (the 50 x 50 pull's 3D model, 149 flops per entry, where a
    /// factorisation costs 1.3 assemblies on two threads; the 20 x 20 pull's has 56 and costs
    /// 0.6).
    double chord_above_flops_per_entry = std::numeric_limits<double>::infinity();
    /// The start is known to be a saddle: its lowest mode (over the free DoFs, D-normalised)
    /// and a shift mu that makes H + mu D positive definite, found on a smaller matrix (the
    /// out-of-plane block of a planar state, where the 3D Hessian is block diagonal). At the
    /// first iteration, where the start is stationary, Newton checks that H is indefinite and
    /// H + mu D is not, and leaves the saddle along that mode instead of searching the shift
    /// itself (~10 factorisations of H). Ignored where the sizes differ or either check fails.
    const Stability* saddle = nullptr;
};

/// Where a symmetric Hessian stands: positive definite, positive semi-definite with neutral
/// modes (rigid motions, free mechanisms), or indefinite (unstable), with its lowest mode.
struct Stability {
    bool stable = false;
    bool neutral = false;     ///< stable only up to modes with eigenvalue ~ 0
    double lowest = 0;        ///< smallest eigenvalue of (H, D) when not definite
    std::vector<double> mode; ///< its eigenvector (D-normalised), when computed
    double shift = 0; ///< with a mode: the mu of the factor of H + mu D left (positive definite)
    int factorizations = 0;       ///< the test's, failed ones included
    std::string describe() const; ///< "positive definite", "indefinite (lowest -3e-12)" ...
};

/// What a stability test must find beyond stable or not.
enum class StabilityDetail {
    Mode,    ///< the lowest eigenvalue and its mode (to step along it)
    Verdict, ///< stable or not only: a Hessian with H + neutral D indefinite is unstable at
             ///< once (lowest is then only bounded, <= -neutral; no mode)
};

/// Stability of the Hessian h (values on pattern p) relative to the per-DoF scale d: tries the
/// unshifted factorisation first; when that fails, finds the lowest mode by inverse iteration
/// with the smallest shift that factorises. Uses `chol`, which must be analysed for p.
Stability assess_stability(SparseSolver& chol, const SparsePattern& p, const std::vector<double>& h,
                           const std::vector<double>& d, double neutral_eigenvalue = 1e-14,
                           StabilityDetail detail = StabilityDetail::Mode);

struct NewtonReport {
    bool converged = false;
    int iterations = 0;
    double residual = 0;
    double energy = 0;
    std::string reason;
    std::vector<double> residual_history;
    int regularized_steps = 0; ///< iterations that needed mu > 0
    int perturbations = 0;
    double tolerance = 0;  ///< the residual tolerance used (the requested one or round-off's)
    std::string stability; ///< at the returned state, when converged
    double assembly_s = 0, factor_s = 0, solve_s = 0;
    /// Of H or H + mu D, failed ones included: the steps' and the stability tests'.
    int factorizations = 0;
    int chord_steps = 0; ///< steps solved with the previous iteration's factor
};

/// Keeps the symbolic factorisation across Newton steps and load steps.
class NewtonSolver {
  public:
    NewtonReport solve(Objective& f, const NewtonOptions& options = {});
    /// Solves H x = b for the Hessian values `h` of `f`'s pattern with the solver's own
    /// factorisation (analysed once per pattern, as in solve()): a load step's tangent. False
    /// when H is not positive definite (x then undefined).
    bool solve_linear(const Objective& f, LinearSolverKind kind, const std::vector<double>& h,
                      const std::vector<double>& b, std::vector<double>& x);
    /// assess_stability of the Hessian values `h` of `f`'s pattern with the solver's own
    /// factorisation (the analysis shared with solve() and solve_linear()).
    Stability stability(const Objective& f, LinearSolverKind kind, const std::vector<double>& h,
                        const std::vector<double>& d, double neutral_eigenvalue,
                        StabilityDetail detail);
    const std::string& ordering() const;
    /// Solves H x = b for the Hessian at the state the last solve() converged at, with the
    /// factorisation that proved it a minimum (no assembly, no factorisation): where that
    /// factor is still the one in hand (no factorisation through this solver since), it was
    /// not shifted, and `f` is still at that state (its free DoFs bit for bit). False
    /// otherwise (x then undefined): the caller assembles and factorises instead.
    bool solve_at_solution(const Objective& f, const std::vector<double>& b,
                           std::vector<double>& x);

  private:
    /// The factorisation for `f`'s pattern and `kind`, analysed when either changed.
    void prepare(const Objective& f, LinearSolverKind kind);
    SparseSolver& checker();
    /// Whether NewtonOptions::saddle holds at the Hessian values `h` (scale `d`): H is
    /// indefinite and H + mu D is not, checker() then holding the factor of H + mu D.
    /// `factorizations` counts the checks' factorisations.
    bool known_saddle(const Stability& saddle, const std::vector<double>& h,
                      const std::vector<double>& d, int& factorizations);
    /// Steps from a saddle (gradient `g`) onto the branch below it along its lowest `mode`
    /// (NewtonOptions::second_order_escape: along Koiter's second-order path).
    bool escape_saddle(Objective& f, const std::vector<double>& mode, const std::vector<double>& g,
                       bool second_order);
    std::unique_ptr<SparseSolver> m_chol;
    /// A direct factorisation for the definiteness check when the steps are solved by an
    /// iterative kind (conjugate gradients cannot prove a minimum).
    std::unique_ptr<SparseSolver> m_check;
    SparsePattern m_pattern;
    std::vector<double> m_hessian; ///< solve()'s Hessian values, its space reused
    /// The last converged state, and whether checker() still holds the unshifted factor of
    /// its Hessian.
    struct Solution {
        bool factored = false;
        std::vector<double> x;
    } m_solution;
    bool at_solution(const Objective& f) const;
};

/// One-shot: a fresh solver for a single solve.
NewtonReport solve_equilibrium(Objective& f, const NewtonOptions& options = {});

} // namespace pdw::sim

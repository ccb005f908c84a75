#pragma once
// Static equilibrium by Newton's method: sparse Cholesky (CHOLMOD, symbolic analysis reused),
// dynamic regularisation with a lumped scale, backtracking (Armijo) line search, convergence
// only at a positive-definite Hessian. Non-convergence is a report, not an exception.

#include "sim/cholmod_solver.hpp"
#include "sim/objective.hpp"

#include <string>
#include <vector>

namespace pdw::sim {

struct NewtonOptions {
    int max_iterations = 300;
    double force_tolerance_n = 1e-7; ///< residual (N) at which equilibrium is reached
    double armijo = 1e-4;
    int max_halvings = 40;
    double mu_min = 1e-10, mu_max = 1e6; ///< regularisation tau (relative to the lumped scale)
    bool require_positive_definite = true;
    int max_perturbations = 20; ///< saddles left along negative curvature (else perturbed)
    double perturbation = 1e-6; ///< mm
    bool naive = false;         ///< plain Newton (full steps, no regularisation): for comparisons
};

struct NewtonReport {
    bool converged = false;
    int iterations = 0;
    double residual = 0;
    double energy = 0;
    std::string reason;
    std::vector<double> residual_history;
    int regularized_steps = 0; ///< iterations that needed mu > 0
    int perturbations = 0;
    double assembly_s = 0, factor_s = 0, solve_s = 0;
};

/// Keeps the symbolic factorisation across Newton steps and load steps.
class NewtonSolver {
  public:
    NewtonReport solve(Objective& f, const NewtonOptions& options = {});
    const std::string& ordering() const { return m_chol.ordering(); }

  private:
    bool escape_saddle(Objective& f, const std::vector<double>& h, const std::vector<double>& d,
                       unsigned seed);
    SparseCholesky m_chol;
    SparsePattern m_pattern;
};

/// One-shot: a fresh solver for a single solve.
NewtonReport solve_equilibrium(Objective& f, const NewtonOptions& options = {});

} // namespace pdw::sim

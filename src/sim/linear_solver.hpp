#pragma once
// The linear solver under Newton's method, behind a pimpl (no CHOLMOD or Eigen in here): sparse
// Cholesky by CHOLMOD (simplicial, the default, or supernodal; the default kind factorises by
// our supernodal factorisation, sim/supernodal.hpp, from 1e7 flops), Eigen's SimplicialLDLT,
// or conjugate gradients preconditioned by an incomplete Cholesky factor. The symbolic analysis is
// done once per pattern; the numeric work per Newton step. Every kind reports a matrix that is
// not positive definite: the direct ones from the factorisation, conjugate gradients from the
// negative curvature it meets while solving.

#include "sim/objective.hpp"

#include <memory>
#include <string>
#include <vector>

namespace pdw::sim {

enum class LinearSolverKind {
    CholmodSimplicial, ///< CHOLMOD's analysis; its simplicial LL^T, ours from 1e7 flops (default)
    CholmodSimplicialOnly, ///< CHOLMOD's simplicial LL^T at every size (two threads its own way)
    CholmodSupernodal,     ///< CHOLMOD LL^T, supernodal (dense BLAS on supernodes)
    EigenLdlt,             ///< Eigen's SimplicialLDLT with its AMD ordering
    ConjugateGradient,     ///< conjugate gradients, incomplete-Cholesky preconditioner
};
/// "cholmod", "cholmod-simplicial", "cholmod-supernodal", "eigen-ldlt", "cg".
const char* linear_solver_name(LinearSolverKind kind);
/// False when `name` is none of linear_solver_name's.
bool parse_linear_solver(const std::string& name, LinearSolverKind& kind);
/// Whether a successful factorize() proves the matrix positive definite (the direct kinds).
bool is_direct(LinearSolverKind kind);

class SparseSolver {
  public:
    explicit SparseSolver(LinearSolverKind kind = LinearSolverKind::CholmodSimplicial);
    ~SparseSolver();
    SparseSolver(const SparseSolver&) = delete;
    SparseSolver& operator=(const SparseSolver&) = delete;

    LinearSolverKind kind() const { return m_kind; }
    /// Symbolic analysis of the upper-triangular pattern (CHOLMOD: AMD, or METIS where it needs
    /// fewer flops, tried from 3000 DoFs where AMD's factor is dense; where the factorisation
    /// can run on two threads (set_threads), also a nested dissection, kept where its planned
    /// two-thread time is lower; Eigen: AMD). Keeps the kind.
    void analyze(const SparsePattern& pattern);
    /// Numeric factorisation of A + diag(shift) (values in pattern order; shift may be empty).
    /// False when the matrix is not positive definite (direct kinds; conjugate gradients: when
    /// the incomplete factor breaks down even with Eigen's diagonal shift).
    bool factorize(const std::vector<double>& values, const std::vector<double>& shift);
    /// Solves A x = b with the last successful factorisation. False (x the last iterate) when
    /// conjugate gradients met negative curvature: A is not positive definite.
    bool solve(const std::vector<double>& b, std::vector<double>& x);
    const std::string& ordering() const { return m_ordering; }
    /// Nonzeros of the Cholesky factor predicted by the symbolic analysis (the fill-in of the
    /// ordering; CHOLMOD kinds, 0 for the others).
    double factor_nonzeros() const;
    /// Floating-point operations of one numeric factorisation, as the symbolic analysis
    /// counts them (CHOLMOD kinds, 0 for the others).
    double factor_flops() const;
    bool analyzed() const;
    /// Threads for the simplicial CHOLMOD factorisation: 0 (the default) as many as the
    /// machine has, at most 2, where a factorisation takes `min_flops` or more; 1: one. Set
    /// before analyze(): two threads factorise the rows of two halves of the elimination tree at
    /// once, and the analysis keeps the ordering (AMD or a nested dissection) that is faster so.
    void set_threads(int threads, double min_flops = 1e7);
    /// The default kind: from how many flops per factorisation (the analysis's count) it
    /// factorises by our supernodal factorisation (dense kernels on the supernodes of CHOLMOD's
    /// supernodal analysis) instead. Set before analyze(); 0: always, infinity: never (as the
    /// kind CholmodSimplicialOnly, which ignores this).
    void set_own_supernodal(double min_flops);
    /// Whether analyze() may start the nested dissection on a second thread beside AMD's
    /// ordering (where it is tried for two threads, from 2 x 10^4 unknowns; the default). The
    /// same orderings either way: off, for the test that checks so.
    void set_concurrent_analysis(bool on);
    /// 2 where factorize() runs on two threads, else 1.
    int factor_threads() const;
    /// Conjugate gradients: iterations of the last solve and whether it reached its tolerance
    /// (relative residual 1e-10 within 10 n iterations).
    int last_iterations() const { return m_iterations; }
    bool last_converged() const { return m_converged; }

  private:
    struct Impl;
    LinearSolverKind m_kind;
    std::unique_ptr<Impl> m;
    std::string m_ordering;
    int m_iterations = 0;
    bool m_converged = true;
};

} // namespace pdw::sim

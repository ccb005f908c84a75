#pragma once
// Sparse Cholesky factorisation of symmetric matrices (SuiteSparse CHOLMOD behind a pimpl):
// symbolic analysis once per pattern with an explicit fill-reducing ordering, numeric
// factorisation per Newton step, with the positive-definiteness check done here.

#include "sim/objective.hpp"

#include <memory>
#include <string>
#include <vector>

namespace pdw::sim {

class SparseCholesky {
  public:
    SparseCholesky();
    ~SparseCholesky();
    SparseCholesky(const SparseCholesky&) = delete;
    SparseCholesky& operator=(const SparseCholesky&) = delete;

    /// Symbolic analysis of the upper-triangular pattern (AMD below ~3000 DoFs, METIS above).
    void analyze(const SparsePattern& pattern);
    /// Numeric factorisation of A + diag(shift) (values in pattern order; shift may be empty).
    /// False when the matrix is not positive definite.
    bool factorize(const std::vector<double>& values, const std::vector<double>& shift);
    /// Solves A x = b with the last successful factorisation.
    void solve(const std::vector<double>& b, std::vector<double>& x);
    const std::string& ordering() const { return m_ordering; }
    bool analyzed() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m;
    std::string m_ordering;
};

} // namespace pdw::sim

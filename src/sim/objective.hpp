#pragma once
// What the Newton solver sees: an energy over a vector of free DoFs with a fixed sparse Hessian
// pattern. Knows nothing of rods.

#include <cstddef>
#include <vector>

namespace pdw::sim {

/// Upper triangle of a symmetric matrix in compressed-column form.
struct SparsePattern {
    std::size_t n = 0;
    std::vector<int> col_start; ///< n + 1
    std::vector<int> row;       ///< row indices, sorted within each column, row <= column
};

class Objective {
  public:
    virtual ~Objective() = default;
    virtual std::size_t size() const = 0;
    virtual void get(std::vector<double>& x) const = 0;
    virtual void set(const std::vector<double>& x) = 0;
    virtual double value() const = 0;                          ///< at the current x
    virtual double value_at(const std::vector<double>& x) = 0; ///< without moving
    /// Gradient and Hessian values (in pattern() order) at the current x.
    virtual void derivatives(std::vector<double>& grad, std::vector<double>& hess_values) = 0;
    virtual const SparsePattern& pattern() const = 0;
    /// Called after each accepted step (rod frames are refreshed here).
    virtual void accept() {}
    /// Positive per-DoF scale for regularisation (lumped stiffness), same units as the Hessian
    /// diagonal.
    virtual void scale(std::vector<double>& d) const = 0;
    /// Residual norm of a gradient in force units (N): moments divided by a length.
    virtual double residual(const std::vector<double>& grad) const = 0;
    /// Breaks a symmetry: a seeded small perturbation of the current x (out of plane first).
    virtual void perturb(double amplitude, unsigned seed) = 0;
    /// The residual (N) that round-off alone produces at this state: the floor below which no
    /// tolerance can be met (0 when unknown).
    virtual double roundoff_residual() const { return 0; }
};

} // namespace pdw::sim

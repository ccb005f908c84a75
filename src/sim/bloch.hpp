#pragma once
// Stability of a periodic state against Bloch waves: the supercell of N x N cells is stable
// exactly where the unit cell's Hessian H(k), the Hermitian matrix of the energy's second
// variation for perturbations that repeat with the phase exp(i k.n) from cell n to cell n + 1,
// is positive semi-definite at every wave k = 2 pi (m1, m2) / N of the supercell (its Hessian is
// block-circulant). The unit cell's stencils are evaluated once per state, each wave costs one
// factorisation of the real form [[Re H, -Im H], [Im H, Re H]] of twice the cell's size, instead
// of assembling and factorising the supercell (N^2 cells).

#include "sim/network.hpp"
#include "sim/newton.hpp"

#include <array>
#include <memory>
#include <vector>

namespace pdw::sim {

/// Where a periodic state stands against the waves of an N x N supercell other than k = 0 (the
/// unit cell's own modes, which need its macro strain: the cell's check).
struct BlochVerdict {
    bool stable = true;
    /// Unstable: the smallest supercell (cells per side) on which an unstable wave repeats, and
    /// that wave's numbers (m1, m2): k = 2 pi m / N over the lattice vectors.
    int cells = 0;
    std::array<int, 2> wave{0, 0};
    int waves = 0; ///< waves factorised
};

class BlochStability {
  public:
    /// Waves over all of `net`'s DoFs but the macro strain (positions, twists, joint rotations,
    /// sliding coordinates: the 3D set, the cell's pinned node included, as a wave k != 0 moves
    /// every cell's copy differently). The real form's pattern is analysed once.
    explicit BlochStability(const RodNetwork& net);
    ~BlochStability();
    BlochStability(const BlochStability&) = delete;
    BlochStability& operator=(const BlochStability&) = delete;

    /// False where a stencil reads one DoF from two cells (a cell too small for its stencils,
    /// RodNetwork::local_hessians): check a supercell instead.
    bool supported() const;
    /// Tests the waves of the N x N supercell at `net`'s current state (one of each pair k, -k,
    /// whose matrices are conjugate), those of the smallest supercells first, and stops at the
    /// first unstable one. `neutral_eigenvalue` as Newton's check (relative to the lumped scale).
    BlochVerdict scan(const RodNetwork& net, int n, double neutral_eigenvalue);
    /// H(k) for k = 2 pi (t1, t2) as dense real and imaginary parts (row-major, size() squared)
    /// at `net`'s current state, and the lumped scale of each of its DoFs (tests: small cells).
    void dense(const RodNetwork& net, double t1, double t2, std::vector<double>& re,
               std::vector<double>& im, std::vector<double>& scale) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

} // namespace pdw::sim

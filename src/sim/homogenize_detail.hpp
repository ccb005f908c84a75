#pragma once
// Helpers shared by the small- and finite-strain homogenisation and the supercell check (not a
// public header).

#include "sim/homogenize.hpp"
#include "sim/network.hpp"

#include <array>
#include <vector>

namespace pdw::sim::detail {

/// Macro strain in the fixed basis (exx, eyy, exy) from (e, a, b) in the basis (d, n) of theta.
void basis_map(double theta, double T[3][3]);
/// The in-plane macro displacement gradient H (row-major 2 x 2) from the macro DoFs h.
std::array<double, 4> macro_matrix(double theta, const double* h, ModelOptions::MacroKinematics k);
/// Sets the macro DoFs (basis of theta) and moves every node affinely with the change of H.
void set_macro(RodNetwork& net, double theta_old, double theta, const double* h_new);
/// Free DoFs of a cell: all but the pinned first node, the out-of-plane ones when planar, and
/// the applied macro strain unless `macro_free_all`.
std::vector<char> cell_free_mask(const RodNetwork& net, bool planar, bool macro_free_all);

/// Finite strain: every direction loaded monotonically from rest (planar, with the 3D checks
/// and continuation of HomogenizationOptions::model_kind); fills res.samples and the report.
void finite_strain(const design::Design& d, const UnitCell& cell, const Section& section,
                   const ModelOptions& mo, PeriodicModel& unit, const std::vector<double>& thetas,
                   const HomogenizationOptions& o, HomogenizationResult& res);

} // namespace pdw::sim::detail

#pragma once
// Numerical homogenisation (after Schumacher et al. 2018): the smallest periodic unit cell of a
// design, periodic boundary conditions by shared DoFs (periodic images of the cell's crossing
// nodes, shifted by the lattice vectors and the macro strain), macro strain as DoFs, and the
// directional Young's modulus E(theta) and Poisson ratio nu(theta) of the sheet.

#include "design/design.hpp"
#include "sim/model.hpp"
#include "sim/newton.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pdw::sim {

/// A periodic cell of one pattern with its connection assignment.
struct UnitCell {
    int pattern = -1;
    int columns = 1, rows = 1;       ///< lattice units of the pattern per cell
    Vec2 a1, a2;                     ///< lattice vectors (mm)
    std::string kind;                ///< "grid", "squares", "circles"
    std::string description() const; ///< e.g. "2 x 2 grid cells, 8 x 8 mm"
};

/// The smallest cell that repeats the pattern and its connections; nullopt with `why` when the
/// design is not periodic (curves, several patterns, overrides).
std::optional<UnitCell> find_unit_cell(const design::Design& design, std::string* why);

struct HomogenizationOptions {
    ModelOptions model;
    /// Discretisation of the cell (overrides model.max_edge_mm): 0.25 mm keeps the bending-
    /// dominated moduli within ~1 % (see tests/sim/test_homogenize.cpp).
    double max_edge_mm = 0.25;
    NewtonOptions newton;
    int directions = 200;           ///< samples over [0, 180) degrees
    std::vector<double> thetas_deg; ///< explicit directions instead (benchmarks, spot checks)
    double strain = 0;              ///< 0: small strain (the tangent); else the applied strain
    int tiles = 1;                  ///< cells per side in the periodic domain (1 = the unit cell)
    int strain_steps = 0;           ///< load steps to the finite strain (0: automatic)
    /// Called with (directions done, total) during finite-strain runs.
    std::function<void(int, int)> progress;
};

struct DirectionSample {
    double theta_deg = 0;
    double e_n_per_mm = 0; ///< dT sigma d / dT eps d, force per unit width
    double nu = 0;         ///< -nT eps n / dT eps d
    bool converged = true;
    int iterations = 0;
};

struct HomogenizationResult {
    UnitCell cell;
    double strain = 0;
    std::string model = "planar";
    std::string model_reason;
    std::size_t dofs = 0, free_dofs = 0;
    double cell_area_mm2 = 0;
    std::vector<DirectionSample> samples;
    bool converged = true;
    std::string reason;
    /// Directions (deg) of zero-stiffness mechanisms (E below 1e-3 of the largest), if any.
    std::vector<double> mechanisms_deg;
    double seconds = 0;
    double e_min() const;
    double e_max() const;
    double theta_of_e_min() const;
    double theta_of_e_max() const;
};

/// Homogenises the design's periodic cell. Throws InputError when the design is not periodic.
HomogenizationResult homogenize(const design::Design& design, const Section& section,
                                const HomogenizationOptions& options = {});

/// The cell's rod network (periodic, with macro-strain DoFs), for tests and tools.
class RodNetwork;
struct PeriodicModel {
    std::unique_ptr<design::StrandGraph> graph; ///< the generated patch the cell was cut from
    std::unique_ptr<RodNetwork> network;
    UnitCell cell;
    PeriodicModel();
    ~PeriodicModel();
    PeriodicModel(PeriodicModel&&) noexcept;
};
PeriodicModel build_periodic_model(const design::Design& design, const UnitCell& cell,
                                   const Section& section, const ModelOptions& options,
                                   int tiles = 1);

} // namespace pdw::sim

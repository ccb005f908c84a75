#pragma once
// Numerical homogenisation (after Schumacher et al. 2018): the smallest periodic unit cell of a
// design, periodic boundary conditions by shared DoFs (periodic images of the cell's crossing
// nodes, shifted by the lattice vectors and the macro strain), macro strain as DoFs, and the
// directional Young's modulus E(theta) and Poisson ratio nu(theta) of the sheet.

#include "design/design.hpp"
#include "sim/model.hpp"
#include "sim/newton.hpp"

#include <array>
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
    /// Discretisation of the cell (overrides model.max_edge_mm), with at least
    /// `min_edges_per_link` edges between crossings whatever the pitch: the error of the
    /// bending-dominated moduli is ~200 % / n^2 for n edges per link (0.8 % at 16).
    double max_edge_mm = 0.25;
    int min_edges_per_link = 16;
    NewtonOptions newton;
    int directions = 200;           ///< samples over [0, 180) degrees
    std::vector<double> thetas_deg; ///< explicit directions instead (benchmarks, spot checks)
    /// Also sample the cell's strand and lattice directions and refine around the maxima, so a
    /// peak of E (a sliding grid along its strands) is never missed (not with thetas_deg).
    bool lattice_directions = true;
    double strain = 0;    ///< 0: small strain (the tangent); else the applied strain
    int tiles = 1;        ///< cells per side in the periodic domain (1 = the unit cell)
    int strain_steps = 0; ///< load steps to the finite strain (0: automatic)
    /// Automatic steps: at most this strain per step. 5 % is as accurate and 1.0-1.9x faster
    /// on the cells of docs/speed-accuracy.md, but squares Type 2 at 90 deg (a second-order
    /// mechanism) then spends its iteration budget before 10 %; one 10 % step lands squares
    /// Type 3 on another branch (13 % off).
    double max_strain_step = 0.02;
    int max_step_halvings = 6; ///< a failed load step is halved at most this often in a row
    /// Strain steps after the first start from the secant of the last two converged states
    /// instead of the last state moved affinely (tests compare the two).
    bool path_predictors = true;
    /// Finite strain: planar (in-plane only), 3d (the 3D model of the largest stability
    /// supercell throughout), or auto: planar, then the 3D Hessian of the cell and of a
    /// supercell of stability_tiles x stability_tiles cells at the planar equilibrium, and 3D
    /// from the last stable load step where one of them is indefinite (0: at least 4 lattice
    /// units of the pattern per side: 4 x 4 cells of a 1 x 1 cell, 2 x 2 of a 2 x 2 one).
    design::SimModel model_kind = design::SimModel::Auto;
    int stability_tiles = 0;
    /// auto: the stability supercell's modes as Bloch waves of the cell (or of the smallest
    /// supercell whose stencils allow it), not by assembling it (off: tests compare the two).
    bool bloch_waves = true;
    /// Newton iterations over all load steps of one direction, per 10 % of applied strain (at
    /// least this many): a mechanism traversed by sliding costs ~100 iterations per load step
    /// (squares with pairs of sliders alike, at 10 %: 2 586 in one direction).
    long max_iterations_per_direction = 5000;
    /// Finite strain, planar and auto: a direction whose load from rest fails is continued at
    /// the full strain from its nearest neighbour in planar equilibrium (stable where checked),
    /// and named (DirectionSample::from_rest_failure); off: it stays a failed direction.
    bool continue_failed = true;
    /// Fault injection for tests of continue_failed: directions (deg, to 1e-9) whose load from
    /// rest is reported failed without being tried.
    std::vector<double> fail_from_rest_deg;
    double time_budget_s = 0; ///< wall clock for the sweep (0: none)
    /// Finite strain: directions solved at once, each on its own copy of the cell (0: the
    /// machine's cores). The samples do not depend on it (tested).
    int threads = 1;
    /// Finite strain: times Newton's residual tolerance (1e-9 EA); the speed-accuracy study's
    /// knob.
    double tolerance_scale = 1;
    /// Finite strain: a direction that a symmetry of the cell (a mirror or a turn that maps
    /// its model onto itself, sim/symmetry.hpp) takes onto another is not solved again but
    /// given that direction's mapped state (off: every direction solved; tests compare the two).
    bool use_symmetry = true;
    /// Finite strain, planar and auto: directions loaded from rest ("anchors") no further apart
    /// than this (deg) along each run of directions to solve; those between two anchors are
    /// continued at the full strain (the macro strain turned, the state predicted by the secant
    /// through the last two directions, one Newton solve) from the first anchor to the other,
    /// and kept where this chain is smooth (no step's state change more than 3x its
    /// predecessor's) and reaches the other anchor's own equilibrium. Else a chain from the
    /// other anchor back is solved too: where each chain reaches the other anchor's own
    /// equilibrium, a direction is kept where the two chains agree (E to branch_tolerance of itself
    /// plus what Newton's tolerance leaves undetermined, nu and the shear to branch_tolerance, the
    /// same limits engaged) and loaded from rest where they do not; else the arc is split at a
    /// direction loaded from rest. 0: every direction loaded from rest.
    double anchor_spacing_deg = 18;
    double branch_tolerance = 1e-4;
    /// Called with (directions done, total) during finite-strain runs.
    std::function<void(int, int)> progress;
};

struct DirectionSample {
    double theta_deg = 0;
    double e_n_per_mm = 0; ///< dT sigma d / dT eps d, force per unit width
    double nu = 0;         ///< -nT eps n / dT eps d
    double shear = 0;      ///< finite strain: the macro shear DoF h2 over the applied strain
    bool converged = true;
    int iterations = 0;
    // Finite strain, loaded from rest along this direction:
    int load_steps = 0;                 ///< load steps taken (attempts included)
    bool limits_engaged = false;        ///< a sliding limit carries load at the end
    std::string model = "planar";       ///< "planar" or "3d"
    int mode_cells = 0;                 ///< 3d: the supercell (cells per side) whose mode buckled
    double buckled_at_strain = 0;       ///< 3d: the last stable planar strain
    double e_planar = 0, nu_planar = 0; ///< 3d: the planar (unstable) equilibrium's values
    std::string reason;                 ///< why it did not converge
    /// Finite strain: the direction (deg) whose solution a symmetry of the cell maps onto this
    /// one (HomogenizationOptions::use_symmetry; its iterations and load steps are 0), or -1.
    double image_of_deg = -1;
    /// Finite strain: not loaded from rest but continued at the full strain from its neighbour
    /// at this direction (deg), between the two directions loaded from rest in anchors_deg
    /// whose chains agree here (HomogenizationOptions::anchor_spacing_deg); -1 otherwise.
    double continued_from_deg = -1;
    std::array<double, 2> anchors_deg{-1, -1};
    /// Finite strain: why its load from rest failed, where it was then continued at the full
    /// strain from its neighbour at continued_from_deg (HomogenizationOptions::continue_failed;
    /// anchors_deg -1); empty otherwise.
    std::string from_rest_failure;
};

struct HomogenizationResult {
    UnitCell cell;
    int tiles = 1; ///< cells per side of the periodic domain it was solved on
    double strain = 0;
    /// Finite strain: the cell's macro kinematics (ModelOptions::MacroKinematics).
    ModelOptions::MacroKinematics kinematics = ModelOptions::MacroKinematics::UniaxialStress;
    std::string model = "planar";
    std::string model_reason;
    /// Finite strain, auto: the supercell (cells per side) whose out-of-plane modes were checked
    /// and how: "bloch-waves" (of the cell, or of the smallest supercell its stencils allow) or
    /// "supercell" (assembled whole); 0 and empty without a check.
    int stability_cells = 0;
    std::string stability_check;
    /// Finite strain: the cell's symmetries used (DirectionSymmetry::describe) and the number
    /// of directions solved (the others are their images).
    std::vector<std::string> symmetries;
    int solved_directions = 0;
    /// Finite strain: of the solved directions, those loaded from rest (the others continued
    /// from a neighbour, DirectionSample::continued_from_deg).
    int rest_directions = 0;
    /// Finite strain: of the solved directions, those continued after their load from rest
    /// failed (DirectionSample::from_rest_failure; not among rest_directions).
    int rescued_directions = 0;
    /// Finite strain: of the solved directions, those continued between two loaded from rest.
    int continued_directions() const {
        return solved_directions - rest_directions - rescued_directions;
    }
    /// Finite strain: HomogenizationOptions::anchor_spacing_deg as used (0: every direction
    /// loaded from rest) and branch_tolerance.
    double anchor_spacing_deg = 0, branch_tolerance = 0;
    std::size_t dofs = 0, free_dofs = 0;
    std::size_t joints = 0, slides = 0; ///< the unit cell's fused joints and sliding coordinates
    double cell_area_mm2 = 0;
    std::vector<DirectionSample> samples;
    /// Small strain: the condensed cell stiffness (energy per cell over the three macro DoFs,
    /// row-major), from which tangent_sample gives E and nu in any direction.
    std::array<double, 9> tangent{};
    bool has_tangent = false;
    bool converged = true;
    std::string reason;
    /// Directions (deg) of zero-stiffness mechanisms (E below 1e-3 of the largest), if any.
    std::vector<double> mechanisms_deg;
    double seconds = 0;
    long iterations = 0; ///< Newton iterations over the sweep
    int converged_count() const;
    // Over the converged samples only (0 when none converged).
    double e_min() const;
    double e_max() const;
    double theta_of_e_min() const;
    double theta_of_e_max() const;
};

/// E and nu along theta_deg from a small-strain result's `tangent` and cell area.
DirectionSample tangent_sample(const std::array<double, 9>& tangent, double cell_area_mm2,
                               double theta_deg);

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

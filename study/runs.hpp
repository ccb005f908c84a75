#pragma once
// The study's runs: one preview or simulate with chosen settings, timed, and what is compared.
// Internal to the study library.

#include "design/design.hpp"
#include "sim/homogenize.hpp"
#include "sim/simulate.hpp"

#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pdw::study {

struct Outcome {
    bool converged = false;
    std::string reason;
    std::vector<std::pair<double, double>> e; ///< preview: (theta deg, E N/mm), sorted
    std::vector<Vec3> u;                      ///< simulate: displacement of every crossing
    double value = 0;
    long dofs = 0, iterations = 0;
    std::string model;
    long joints = 0, sliding = 0;
};

Outcome run_preview(const design::Design& d, const sim::HomogenizationOptions& o);
/// `load` scales the prescribed displacements and forces of the design's simulation block.
Outcome run_simulate(const design::Design& d, design::SimulationSpec spec,
                     const sim::SimulationOptions& o, double load = 1);

/// The wall time of one call of f, whose outcome lands in `out` (the chart repeats its calls
/// itself, round by round over a case's settings).
double timed(const std::function<Outcome()>& f, Outcome& out);

/// Relative errors: E at the same directions (max difference over the largest reference E);
/// E(theta) of `a` interpolated at the reference's directions (periodic over 180 deg); the
/// crossings' displacements and the largest displacement anywhere (max difference over the
/// largest, the mirror image z -> -z counted as the same state: a buckled sheet may buckle
/// either way).
double error_same_directions(const Outcome& a, const Outcome& ref);
double error_interpolated(const Outcome& a, const Outcome& ref);
double error_displacement(const Outcome& a, const Outcome& ref);

/// Design JSON for generated cases.
std::string grid_json(double pitch_mm, const std::string& connection);

} // namespace pdw::study

#pragma once
// Simulation results as files: JSON (numbers), SVG (top and side view, rest vs deformed) and
// VTK PolyData (.vtp, for ParaView).

#include "sim/simulate.hpp"

#include <string>

namespace pdw::sim {

std::string simulation_json(const SimulationResult& r, const std::string& design_name);
std::string simulation_svg(const SimulationResult& r, const std::string& title);
std::string simulation_vtp(const SimulationResult& r);
/// A few lines for the terminal.
std::string simulation_summary(const SimulationResult& r);

} // namespace pdw::sim

#pragma once
// Simulation results as files: JSON (numbers), SVG (top and side view, rest vs deformed) and
// VTK PolyData (.vtp, for ParaView).

#include "sim/homogenize.hpp"
#include "sim/simulate.hpp"

#include <string>

namespace pdw::sim {

/// The simulated patch as pictures need it: per rod (strand piece) its rest and deformed
/// polylines (mm), and the boundary conditions: supported nodes (a position DoF held; z in a
/// planar model does not count) and loaded nodes with their dead load.
struct SimulationScene {
    std::vector<std::vector<Vec3>> rest, deformed;
    std::vector<int> rod_strand; ///< graph strand index of each rod
    struct Support {
        Vec3 rest, deformed;
        bool moved = false; ///< held at a prescribed displacement (a pull), not in place
    };
    std::vector<Support> supports;
    struct Load {
        Vec3 at;      ///< deformed position
        Vec3 force_n; ///< N
    };
    std::vector<Load> loads;
    /// Per network node: 0 free, 1 supported, 2 pulled (held at a prescribed displacement),
    /// 3 loaded.
    std::vector<int> node_condition;
};
SimulationScene simulation_scene(const SimulationResult& r);

std::string simulation_json(const SimulationResult& r, const std::string& design_name);
std::string simulation_svg(const SimulationResult& r, const std::string& title);
/// VTK PolyData (.vtp, ParaView): one line cell per edge with its strand, rod and elastic
/// energy; per point the displacement, rest position, dead load, crossing id and type, slide
/// and boundary condition; the strands' names and the load factor as field data. `step` >= 0:
/// the state after that load step (SimulationResult::step_states) instead of the final one.
std::string simulation_vtp(const SimulationResult& r, int step = -1);
/// ParaView's collection (.pvd) of one .vtp per load step (`vtp_files`, relative to it), with
/// the load factor as time.
std::string simulation_pvd(const SimulationResult& r, const std::vector<std::string>& vtp_files);
/// A few lines for the terminal.
std::string simulation_summary(const SimulationResult& r);

/// `pdwcam preview` outputs: the samples as JSON, polar plots of E(theta) and nu(theta) as SVG,
/// and the terminal summary (and its one-line form for the main job and batch manifests).
std::string homogenization_json(const HomogenizationResult& r, const std::string& design_name);
/// How the polar plot draws E: a linear radius (default) or a logarithmic one over up to four
/// decades below the largest E (a 1 N/mm minimum stays visible next to 171.8).
struct PolarOptions {
    bool log_scale = false;
};
std::string homogenization_svg(const HomogenizationResult& r, const std::string& title,
                               const PolarOptions& options = {});
std::string homogenization_summary(const HomogenizationResult& r);
std::string homogenization_one_line(const HomogenizationResult& r);

} // namespace pdw::sim

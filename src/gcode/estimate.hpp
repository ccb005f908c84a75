#pragma once
// Print-time estimate from a trapezoidal motion planner: per-axis feed and acceleration limits,
// classic-jerk junction speeds, forward/backward passes over the whole move list.

#include "gcode/preset.hpp"
#include "gcode/toolpath.hpp"

#include <vector>

namespace pdw::gcode {

struct MotionEstimate {
    double total_s = 0;
    std::vector<double> move_s; ///< time of each move (0 for commands)
};

/// Estimates the motion time of `moves` starting at rest at `start` (relative E).
MotionEstimate estimate_motion(const std::vector<Move>& moves, Vec3 start, const Printer& printer);

/// "1h 2m 3s" / "12m 5s" / "42s", as PrusaSlicer writes it.
std::string format_duration(double seconds);

} // namespace pdw::gcode

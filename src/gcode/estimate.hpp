#pragma once
// Print-time estimate from a trapezoidal motion planner like the firmware's: per-axis feed and
// acceleration limits, classic-jerk junction speeds, and a lookahead of a fixed number of
// blocks (Prusa firmware: 16). Streaming, constant memory: usable on files of any size.

#include "core/geometry.hpp"
#include "gcode/toolpath.hpp"
#include "presets/presets.hpp"

#include <array>
#include <cstddef>
#include <deque>
#include <functional>
#include <vector>

namespace pdw::gcode {

/// Kinematic limits the planner uses (from a printer preset).
struct MotionLimits {
    std::array<double, 4> max_feed{}, max_accel{}, jerk{}; ///< X, Y, Z, E (mm/s, mm/s²)
    double accel_extruding = 1250, accel_travel = 1250, accel_retract = 1250;
    std::size_t lookahead = 16;
    static MotionLimits from(const presets::Printer& p);
};

/// Streaming planner: feed it moves in order; it reports each move's time once the move has
/// left the lookahead window (through `on_done(tag, seconds)`), and everything on finish().
class MotionPlanner {
  public:
    using Done = std::function<void(std::size_t tag, double seconds)>;
    MotionPlanner(const MotionLimits& limits, Vec3 start, Done on_done);

    /// A linear move to `to` with relative extrusion `e` at `feed_mm_per_min`.
    void add(Vec3 to, double e, double feed_mm_per_min, std::size_t tag);
    /// A dwell or other pause: drains the buffer (the machine stops).
    void stop();
    void finish() { stop(); }
    double total_s() const { return m_total; }
    Vec3 position() const { return m_pos; }

  private:
    struct Block {
        double length = 0, v_max = 0, accel = 0, v_entry_max = 0, v_entry = 0;
        double u[4] = {0, 0, 0, 0};
        std::size_t tag = 0;
    };
    double stop_speed(const Block& b) const;
    void replan();
    void finalize_front(bool stopping);

    MotionLimits m_lim;
    Vec3 m_pos;
    Done m_done;
    std::deque<Block> m_blocks;
    bool m_have_prev = false;
    Block m_prev; ///< the last block added (for junction speeds), even if finalised
    double m_total = 0;
};

struct MotionEstimate {
    double total_s = 0;
    std::vector<double> move_s; ///< time of each move (0 for commands)
};

/// Estimates the motion time of `moves` starting at rest at `start` (relative E).
MotionEstimate estimate_motion(const std::vector<Move>& moves, Vec3 start,
                               const presets::Printer& printer);

/// "1h 2m 3s" / "12m 5s" / "42s", as PrusaSlicer writes it.
std::string format_duration(double seconds);

} // namespace pdw::gcode

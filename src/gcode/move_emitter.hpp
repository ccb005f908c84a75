#pragma once
// Appends moves to a toolpath with the fabrication model's travel rule: retract, rise above
// everything printed so far, travel, lower; unretract before the next extrusion. Shared by the
// planner and the plate stitcher.

#include "gcode/toolpath.hpp"
#include "presets/presets.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pdw::gcode {

class MoveEmitter {
  public:
    MoveEmitter(Toolpath& out, const presets::Process& process) : m_out(out), m_p(process) {}

    void start_at(Vec3 p) { m_pos = p; }
    Vec3 pos() const { return m_pos; }
    double top() const { return m_top; }
    bool retracted() const { return m_retracted; }

    void linear(Vec3 to, double e, double feed, Role role) {
        Move m;
        m.to = to;
        m.e = e;
        m.feed_mm_per_min = feed;
        m.role = role;
        m_out.moves.push_back(m);
        m_pos = to;
    }
    /// An extruding move (unretracting first): records the deposit's height.
    void extrude(Vec3 to, double e, double feed, Role role) {
        if (m_retracted)
            unretract();
        linear(to, e, feed, role);
        m_top = std::max(m_top, to.z);
    }
    void command(const std::string& line) {
        Move m;
        m.kind = Move::Kind::Command;
        m.command = static_cast<std::uint32_t>(m_out.commands.size());
        m_out.commands.push_back(line);
        m_out.moves.push_back(m);
    }
    void retract() {
        if (!m_retracted && m_p.retract_length_mm > 0) {
            linear(m_pos, -m_p.retract_length_mm, m_p.retract_feed_mm_per_min, Role::Travel);
            m_retracted = true;
        }
    }
    void unretract() {
        linear(m_pos, m_p.retract_length_mm, m_p.retract_feed_mm_per_min, Role::Travel);
        m_retracted = false;
    }
    /// Travel to `target`: retract, rise to travel_clearance above everything printed so far,
    /// move, lower. Nothing when already there.
    void travel_to(Vec3 target) {
        if (std::hypot(std::hypot(target.x - m_pos.x, target.y - m_pos.y), target.z - m_pos.z) <
            1e-6)
            return;
        retract();
        double safe = std::max({m_pos.z, m_top + m_p.travel_clearance_mm, target.z});
        if (safe > m_pos.z + 1e-9)
            linear({m_pos.x, m_pos.y, safe}, 0, m_p.z_feed_mm_per_min, Role::Travel);
        linear({target.x, target.y, safe}, 0, m_p.travel_feed_mm_per_min, Role::Travel);
        if (target.z < safe - 1e-9)
            linear(target, 0, m_p.z_feed_mm_per_min, Role::Travel);
    }
    /// Leaves the nozzle retracted and clear of the part (capped at `z_max`).
    void park(double z_max) {
        retract();
        double clear = std::min(z_max, m_top + m_p.travel_clearance_mm);
        if (clear > m_pos.z)
            linear({m_pos.x, m_pos.y, clear}, 0, m_p.z_feed_mm_per_min, Role::Travel);
    }

  private:
    Toolpath& m_out;
    const presets::Process& m_p;
    Vec3 m_pos;
    double m_top = 0;
    bool m_retracted = false;
};

/// The part-fan command for a percentage (M107 for off).
inline std::string fan_command(double percent) {
    int s = static_cast<int>(std::lround(percent / 100.0 * 255.0));
    return s > 0 ? "M106 S" + std::to_string(s) : "M107";
}

} // namespace pdw::gcode

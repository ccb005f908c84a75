#include "gcode/estimate.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::gcode {

namespace {

double trapezoid_time(double L, double vi, double vf, double vmax, double a) {
    double da = (vmax * vmax - vi * vi) / (2 * a);
    double dd = (vmax * vmax - vf * vf) / (2 * a);
    if (da + dd <= L)
        return (vmax - vi) / a + (vmax - vf) / a + (L - da - dd) / vmax;
    double vp = std::sqrt(std::max(0.0, (2 * a * L + vi * vi + vf * vf) / 2));
    return std::max(0.0, (vp - vi) / a) + std::max(0.0, (vp - vf) / a);
}

} // namespace

MotionLimits MotionLimits::from(const presets::Printer& p) {
    MotionLimits l;
    l.max_feed = {p.max_feed_mm_per_s.x, p.max_feed_mm_per_s.y, p.max_feed_mm_per_s.z,
                  p.max_feed_mm_per_s.e};
    l.max_accel = {p.max_accel_mm_per_s2.x, p.max_accel_mm_per_s2.y, p.max_accel_mm_per_s2.z,
                   p.max_accel_mm_per_s2.e};
    l.jerk = {p.jerk_mm_per_s.x, p.jerk_mm_per_s.y, p.jerk_mm_per_s.z, p.jerk_mm_per_s.e};
    l.accel_extruding = p.accel_extruding;
    l.accel_travel = p.accel_travel;
    l.accel_retract = p.accel_retract;
    return l;
}

MotionPlanner::MotionPlanner(const MotionLimits& limits, Vec3 start, Done on_done)
    : m_lim(limits), m_pos(start), m_done(std::move(on_done)) {}

double MotionPlanner::stop_speed(const Block& b) const {
    double v = b.v_max;
    for (int a = 0; a < 4; ++a)
        if (std::abs(b.u[a]) > 1e-12)
            v = std::min(v, m_lim.jerk[a] / std::abs(b.u[a]));
    return v;
}

void MotionPlanner::add(Vec3 to, double e, double feed_mm_per_min, std::size_t tag) {
    double d[4] = {to.x - m_pos.x, to.y - m_pos.y, to.z - m_pos.z, e};
    m_pos = to;
    double lxyz = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    Block b;
    b.tag = tag;
    b.length = lxyz > 1e-9 ? lxyz : std::abs(d[3]);
    if (b.length < 1e-9 || !(feed_mm_per_min > 0)) {
        m_done(tag, 0.0);
        return;
    }
    for (int a = 0; a < 4; ++a)
        b.u[a] = d[a] / b.length;
    b.v_max = feed_mm_per_min / 60.0;
    b.accel =
        lxyz > 1e-9 ? (e > 0 ? m_lim.accel_extruding : m_lim.accel_travel) : m_lim.accel_retract;
    for (int a = 0; a < 4; ++a) {
        double ua = std::abs(b.u[a]);
        if (ua > 1e-12) {
            b.v_max = std::min(b.v_max, m_lim.max_feed[a] / ua);
            b.accel = std::min(b.accel, m_lim.max_accel[a] / ua);
        }
    }
    if (!m_have_prev || m_blocks.empty()) {
        b.v_entry_max = stop_speed(b); // starting from rest
    } else {
        const Block& p = m_prev;
        double vj = std::min(p.v_max, b.v_max);
        double factor = 1.0;
        for (int a = 0; a < 4; ++a) {
            double dv = std::abs(vj * p.u[a] - vj * b.u[a]);
            if (dv > m_lim.jerk[a])
                factor = std::min(factor, m_lim.jerk[a] / dv);
        }
        b.v_entry_max = vj * factor;
    }
    if (m_blocks.empty())
        b.v_entry = b.v_entry_max;
    m_prev = b;
    m_have_prev = true;
    m_blocks.push_back(b);
    replan();
    while (m_blocks.size() > m_lim.lookahead)
        finalize_front(false);
}

void MotionPlanner::replan() {
    // Backward: the newest block must be able to stop; then each entry is limited by what the
    // following block allows. The front block's entry is already fixed.
    // Entries only grow as blocks are appended; once one is at its junction limit, the blocks
    // before it cannot change, so both passes start there.
    std::size_t n = m_blocks.size();
    double exit = stop_speed(m_blocks[n - 1]);
    std::size_t first = 1;
    for (std::size_t k = n; k-- > 1;) {
        Block& b = m_blocks[k];
        b.v_entry = std::min(b.v_entry_max, std::sqrt(exit * exit + 2 * b.accel * b.length));
        exit = b.v_entry;
        if (b.v_entry == b.v_entry_max && k + 1 < n) {
            first = k;
            break;
        }
    }
    // Forward: entries limited by what acceleration from the previous entry reaches.
    for (std::size_t k = first; k < n; ++k) {
        const Block& p = m_blocks[k - 1];
        double reach = std::sqrt(p.v_entry * p.v_entry + 2 * p.accel * p.length);
        m_blocks[k].v_entry = std::min(m_blocks[k].v_entry, reach);
    }
}

void MotionPlanner::finalize_front(bool stopping) {
    Block b = m_blocks.front();
    m_blocks.pop_front();
    double vf = m_blocks.empty() || stopping ? stop_speed(b) : m_blocks.front().v_entry;
    vf = std::min(vf, std::sqrt(b.v_entry * b.v_entry + 2 * b.accel * b.length));
    if (!m_blocks.empty() && !stopping)
        m_blocks.front().v_entry = vf;
    double t = trapezoid_time(b.length, b.v_entry, vf, std::max({b.v_max, b.v_entry, vf}), b.accel);
    m_total += t;
    m_done(b.tag, t);
}

void MotionPlanner::stop() {
    // The buffer is planned to come to rest after its last block.
    while (!m_blocks.empty())
        finalize_front(false);
    m_have_prev = false;
}

MotionEstimate estimate_motion(const std::vector<Move>& moves, Vec3 start,
                               const presets::Printer& pr) {
    MotionEstimate out;
    out.move_s.assign(moves.size(), 0.0);
    MotionPlanner planner(MotionLimits::from(pr), start,
                          [&](std::size_t tag, double s) { out.move_s[tag] = s; });
    for (std::size_t i = 0; i < moves.size(); ++i)
        if (moves[i].kind == Move::Kind::Linear)
            planner.add(moves[i].to, moves[i].e, moves[i].feed_mm_per_min, i);
    planner.finish();
    out.total_s = planner.total_s();
    return out;
}

std::string format_duration(double seconds) {
    long s = std::lround(std::max(0.0, seconds));
    long h = s / 3600, m = (s % 3600) / 60, sec = s % 60;
    std::string out;
    if (h > 0)
        out += std::to_string(h) + "h ";
    if (h > 0 || m > 0)
        out += std::to_string(m) + "m ";
    out += std::to_string(sec) + "s";
    return out;
}

} // namespace pdw::gcode

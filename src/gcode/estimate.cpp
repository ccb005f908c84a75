#include "gcode/estimate.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::gcode {

namespace {

struct Block {
    double length = 0;  // mm (xyz, or |e| for extruder-only moves)
    double v_max = 0;   // mm/s
    double accel = 0;   // mm/s²
    double u[4] = {0, 0, 0, 0};
    double v_entry = 0; // planned
    double v_entry_max = 0;
    std::size_t move = 0;
};

double trapezoid_time(double L, double vi, double vf, double vmax, double a) {
    double da = (vmax * vmax - vi * vi) / (2 * a);
    double dd = (vmax * vmax - vf * vf) / (2 * a);
    if (da + dd <= L)
        return (vmax - vi) / a + (vmax - vf) / a + (L - da - dd) / vmax;
    double vp = std::sqrt(std::max(0.0, (2 * a * L + vi * vi + vf * vf) / 2));
    return std::max(0.0, (vp - vi) / a) + std::max(0.0, (vp - vf) / a);
}

} // namespace

MotionEstimate estimate_motion(const std::vector<Move>& moves, Vec3 start, const Printer& pr) {
    MotionEstimate out;
    out.move_s.assign(moves.size(), 0.0);
    const double maxf[4] = {pr.max_feed_mm_per_s.x, pr.max_feed_mm_per_s.y, pr.max_feed_mm_per_s.z,
                            pr.max_feed_mm_per_s.e};
    const double maxa[4] = {pr.max_accel_mm_per_s2.x, pr.max_accel_mm_per_s2.y,
                            pr.max_accel_mm_per_s2.z, pr.max_accel_mm_per_s2.e};
    const double jerk[4] = {pr.jerk_mm_per_s.x, pr.jerk_mm_per_s.y, pr.jerk_mm_per_s.z,
                            pr.jerk_mm_per_s.e};
    std::vector<Block> blocks;
    Vec3 pos = start;
    for (std::size_t i = 0; i < moves.size(); ++i) {
        const Move& m = moves[i];
        if (m.kind != Move::Kind::Linear)
            continue;
        double d[4] = {m.to.x - pos.x, m.to.y - pos.y, m.to.z - pos.z, m.e};
        pos = m.to;
        double lxyz = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        Block b;
        b.move = i;
        b.length = lxyz > 1e-9 ? lxyz : std::abs(d[3]);
        if (b.length < 1e-9)
            continue;
        for (int a = 0; a < 4; ++a)
            b.u[a] = d[a] / b.length;
        b.v_max = m.feed_mm_per_min / 60.0;
        b.accel = lxyz > 1e-9 ? (m.e > 0 ? pr.accel_extruding : pr.accel_travel) : pr.accel_retract;
        for (int a = 0; a < 4; ++a) {
            double ua = std::abs(b.u[a]);
            if (ua > 1e-12) {
                b.v_max = std::min(b.v_max, maxf[a] / ua);
                b.accel = std::min(b.accel, maxa[a] / ua);
            }
        }
        blocks.push_back(b);
    }
    auto from_rest = [&](const Block& b) {
        double v = b.v_max;
        for (int a = 0; a < 4; ++a)
            if (std::abs(b.u[a]) > 1e-12)
                v = std::min(v, jerk[a] / std::abs(b.u[a]));
        return v;
    };
    std::size_t n = blocks.size();
    for (std::size_t i = 0; i < n; ++i) {
        Block& b = blocks[i];
        if (i == 0) {
            b.v_entry_max = from_rest(b);
            continue;
        }
        const Block& p = blocks[i - 1];
        double vj = std::min(p.v_max, b.v_max);
        double factor = 1.0;
        for (int a = 0; a < 4; ++a) {
            double dv = std::abs(vj * p.u[a] - vj * b.u[a]);
            if (dv > jerk[a])
                factor = std::min(factor, jerk[a] / dv);
        }
        b.v_entry_max = vj * factor;
    }
    // Backward pass (exit of the last block: a stop at jerk speed), then forward pass.
    std::vector<double> v_exit(n, 0.0);
    for (std::size_t k = n; k-- > 0;) {
        Block& b = blocks[k];
        double exit = k + 1 < n ? blocks[k + 1].v_entry : from_rest(b);
        v_exit[k] = exit;
        b.v_entry = std::min(b.v_entry_max, std::sqrt(exit * exit + 2 * b.accel * b.length));
    }
    for (std::size_t k = 0; k < n; ++k) {
        Block& b = blocks[k];
        double vi = b.v_entry;
        double vf_max = std::sqrt(vi * vi + 2 * b.accel * b.length);
        double vf = std::min(v_exit[k], vf_max);
        if (k + 1 < n)
            blocks[k + 1].v_entry = std::min(blocks[k + 1].v_entry, vf);
        double t = trapezoid_time(b.length, vi, vf, std::max(b.v_max, std::max(vi, vf)), b.accel);
        out.move_s[b.move] = t;
        out.total_s += t;
    }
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

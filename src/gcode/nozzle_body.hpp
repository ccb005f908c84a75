#pragma once
// The nozzle's body as a solid: a flat tip of radius r_tip at the nozzle height, widening above
// it as a cone of half-angle alpha from the vertical (presets::Printer's
// nozzle_tip_diameter_mm and nozzle_cone_half_angle_deg). One home for the lint's
// nozzle-body rule and the channel planner's feet, which must agree.

#include "core/geometry.hpp"
#include "presets/presets.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::gcode {

/// What the planner keeps between the nozzle's body and an earlier deposit where it lands
/// beside one (the lint reports contact deeper than its contact tolerance, 0.02 mm).
constexpr double NOZZLE_BODY_MARGIN_MM = 0.05;

struct NozzleBody {
    double r_tip = 0.5;
    double tan_a = 1.0;

    static NozzleBody of(const presets::Printer& pr) {
        return {pr.nozzle_tip_diameter_mm / 2,
                std::tan(pr.nozzle_cone_half_angle_deg * PI / 180.0)};
    }

    /// Distance from a point at horizontal distance r from the nozzle's axis and dz above its
    /// tip to the body (0 inside it). The body is taken as an unbounded cone: conservative
    /// above its real height, which weaves (a few mm tall) never reach.
    double distance(double r, double dz) const {
        if (dz >= 0 && r <= r_tip + dz * tan_a)
            return 0;
        // The boundary: the tip's disc, from the axis to (r_tip, 0), and the cone's ray.
        double to_disc = r <= r_tip ? std::abs(dz) : std::hypot(r - r_tip, dz);
        const double n = std::hypot(tan_a, 1.0);
        const double ux = tan_a / n, uz = 1.0 / n;
        double t = std::max(0.0, (r - r_tip) * ux + dz * uz);
        double to_cone = std::hypot(r - r_tip - t * ux, dz - t * uz);
        return std::min(to_disc, to_cone);
    }

    /// The smallest horizontal distance from the nozzle's axis at which a round bead of radius
    /// `bead_r` whose centre lies dz above the tip keeps `clearance` from the body.
    double clear_radius(double dz, double bead_r, double clearance) const {
        const double need = bead_r + clearance;
        if (dz <= -need)
            return 0; // wholly below the tip
        // distance() grows monotonically with r: bisect on [0, far].
        double lo = 0, hi = r_tip + std::max(dz, 0.0) * tan_a + need * 2 + 1;
        if (distance(lo, dz) >= need)
            return 0;
        for (int i = 0; i < 60; ++i) {
            double mid = 0.5 * (lo + hi);
            (distance(mid, dz) >= need ? hi : lo) = mid;
        }
        return hi;
    }
};

} // namespace pdw::gcode

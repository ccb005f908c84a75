// Toolpath planning. See docs/fabrication.md for the model and the derivations of the limits.
#include "gcode/toolpath.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "gcode/move_emitter.hpp"
#include "gcode/nozzle_body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace pdw::gcode {

using design::ConnectionType;
using design::Crossing;
using design::Strand;
using design::StrandGraph;

Vec2 Placement::to_bed(Vec2 p) const {
    return target + rotated(p - centre, rotation_rad);
}

const char* role_colour(Role r) {
    switch (r) {
    case Role::BottomStrand:
        return "#2060c0";
    case Role::TopStrand:
        return "#20a040";
    case Role::Channel:
        return "#e06000";
    case Role::Travel:
        return "#b0b0b0";
    }
    return "#000000";
}

const char* role_type_name(Role r) {
    switch (r) {
    case Role::BottomStrand:
        return "Bottom strand";
    case Role::TopStrand:
        return "Top strand";
    case Role::Channel:
        return "Channel";
    case Role::Travel:
        return "Travel";
    }
    return "";
}

const char* role_viewer_name(Role r) {
    // PrusaSlicer's own extrusion roles, so its G-code viewer shows a legend and per-role
    // times instead of one "Unknown" role: the bottom strand is the outline on the bed, the
    // lifted strand a bridge, the channel an overhang.
    switch (r) {
    case Role::BottomStrand:
        return "External perimeter";
    case Role::TopStrand:
        return "Bridge infill";
    case Role::Channel:
        return "Overhang perimeter";
    case Role::Travel:
        return "Custom";
    }
    return "";
}

double strand_area_mm2(double width_mm, double height_mm, bool in_air) {
    if (in_air)
        return PI * width_mm * width_mm / 4.0;
    double a = std::max(width_mm, height_mm), b = std::min(width_mm, height_mm);
    return (a - b) * b + PI * b * b / 4.0;
}

double filament_per_mm(double area_mm2, double filament_diameter_mm) {
    return area_mm2 / (PI * filament_diameter_mm * filament_diameter_mm / 4.0);
}

namespace {

constexpr double EPS = 1e-9;

std::string mm(double v) {
    return format_fixed(v, 2) + " mm";
}

enum class Occ { Over, Under, Fused };

struct Zone {
    double lo = 0, hi = 0; ///< arc-length extent on the strand
    int crossing = -1;     ///< index into graph.crossings
    Occ kind = Occ::Fused;
    double plateau_lo = 0, plateau_hi = 0, z = -1; ///< lift profile (z < 0: no lift)
    std::string what;
};

struct Run {
    int strand = -1;
    double s0 = 0, s1 = 0; ///< s1 > s0; closed strands may run past the length (wrap)
    int phase = 1;
};

struct ChannelPlan {
    int crossing = -1;
    double s = 0; ///< on the bottom strand
    int dir = 1;  ///< +1: the extended half lies towards increasing arc length
    double a1 = 0, a2 = 0;
};

/// Half-length, along a strand, of the region where another strand of width w crossing at
/// `angle` overlaps it (both of width w).
double footprint_half(double w, double angle_deg) {
    double th = angle_deg * PI / 180.0;
    return 0.5 * w * (1 + std::cos(th)) / std::sin(th);
}

class Planner {
  public:
    Planner(const design::Design& d, const StrandGraph& g, const presets::PresetSet& p)
        : m_design(d), m_graph(g), m_pre(p), m_proc(p.process), m_w(p.process.strand_width_mm),
          m_h(p.process.strand_height_mm),
          m_ef_area(PI * p.printer.filament_diameter_mm * p.printer.filament_diameter_mm / 4),
          m_bed(p.process.bed_nozzle_z()),
          m_body_clear(NozzleBody::of(p.printer).clear_radius(p.process.lift_gap_mm + m_h - m_w / 2,
                                                              m_w / 2, NOZZLE_BODY_MARGIN_MM)) {}

    /// The points a channel's nozzle passes from its rising leg into its falling one. A sharp
    /// apex (the default, as the paper) reverses the Z velocity at once (at the channel feed
    /// and the legs' slope, ~8 mm/s against the MK3S's Z jerk of 0.4 mm/s), so the firmware
    /// all but stops there. With channel_apex_speed_fraction f > 0 the turn is rounded, as a
    /// quadratic Bezier from a point on each leg with the sharp apex as control point, in as
    /// few segments as keep every junction's change of Z velocity within jerk / f (the firmware
    /// then keeps at least f of the feed through the turn). The rounding stays within the
    /// slider's overlap with the channel along each leg, where the straight legs stand higher
    /// than at the overlap's edge, so the clearance over the slider holds (the curve is never
    /// lower than its two ends).
    std::vector<Vec3> rounded_apex(const Vec3& start, const Vec3& apex, const Vec3& end,
                                   Vec2 slider_dir) const {
        const double fraction = m_proc.channel_apex_speed_fraction;
        if (fraction <= 0)
            return {apex};
        // The overlap along each leg, at that leg's own angle to the slider (the legs are
        // chords: on a curved bottom strand their angles differ from the crossing's).
        auto reach = [&](const Vec3& foot) {
            const Vec2 leg{foot.x - apex.x, foot.y - apex.y};
            const double l = norm(leg);
            if (!(l > 0))
                return 0.0;
            const double cs =
                std::min(1.0, std::abs(dot(leg, slider_dir)) / (l * norm(slider_dir)));
            return footprint_half(m_w, std::acos(cs) * 180.0 / PI) / l;
        };
        const double f = std::min({0.5, reach(start), reach(end)});
        const Vec3 p_in = apex + f * (start - apex), p_out = apex + f * (end - apex);
        const double v = m_proc.channel_feed_mm_per_min / 60.0;
        const double jerk = m_pre.printer.jerk_mm_per_s.z;
        auto vz = [&](const Vec3& a, const Vec3& b) {
            const double l = norm(b - a);
            return l > 0 ? v * (b.z - a.z) / l : 0.0;
        };
        // Checked as written: coordinates rounded to the G-code's decimals (on 0.03 mm segments
        // the rounding alone moves a Z velocity by ~0.1 mm/s).
        const double q = std::pow(10.0, XYZ_DECIMALS);
        auto written = [&](const Vec3& p) {
            return Vec3{std::round(p.x * q) / q, std::round(p.y * q) / q, std::round(p.z * q) / q};
        };
        const Vec3 from = written(start), to = written(end);
        std::vector<Vec3> pts;
        for (int n = 1; n <= MAX_APEX_SEGMENTS; ++n) {
            pts.assign(1, written(p_in));
            for (int k = 1; k <= n; ++k) {
                const double t = static_cast<double>(k) / n;
                pts.push_back(
                    written((1 - t) * (1 - t) * p_in + 2 * t * (1 - t) * apex + t * t * p_out));
            }
            double worst = std::abs(vz(pts[0], pts[1]) - vz(from, pts[0]));
            for (std::size_t i = 1; i + 1 < pts.size(); ++i)
                worst = std::max(worst, std::abs(vz(pts[i], pts[i + 1]) - vz(pts[i - 1], pts[i])));
            worst =
                std::max(worst, std::abs(vz(pts.back(), to) - vz(pts[pts.size() - 2], pts.back())));
            if (worst * fraction <= jerk)
                break;
        }
        return pts;
    }
    static constexpr int MAX_APEX_SEGMENTS = 24;

    /// Channel shapes and orientation only (no refusals), for feature_reach.
    std::vector<FeatureReach> reach() {
        m_lenient = true;
        plan_zones();
        std::vector<FeatureReach> out(m_graph.crossings.size());
        for (std::size_t ci = 0; ci < m_graph.crossings.size(); ++ci) {
            const Crossing& c = m_graph.crossings[ci];
            const double fp = footprint_half(m_w, c.angle_deg);
            out[ci].back = {fp, fp};
            out[ci].fwd = {fp, fp};
        }
        for (const ChannelPlan& ch : m_channels) {
            const Crossing& c = m_graph.crossings[ch.crossing];
            const int bottom = 1 - c.slider;
            out[ch.crossing].back[bottom] = (ch.dir > 0 ? ch.a1 : ch.a2) + m_w / 2;
            out[ch.crossing].fwd[bottom] = (ch.dir > 0 ? ch.a2 : ch.a1) + m_w / 2;
        }
        keep_sliders_lifted();
        for (const auto& [ci, dir, room] : m_slide_room)
            out[ci].slide_room[dir > 0 ? 1 : 0] = room;
        return out;
    }

    Toolpath plan() {
        place_on_bed();
        build_zones();
        build_runs();
        record_lifts();
        keep_sliders_lifted();
        add_laps();
        emit();
        return std::move(m_out);
    }

  private:
    const design::Design& m_design;
    const StrandGraph& m_graph;
    const presets::PresetSet& m_pre;
    const presets::Process& m_proc;
    double m_w, m_h, m_ef_area;
    double m_bed;           ///< nozzle height of strands on the bed (h less the first-layer squish)
    double m_body_clear;    ///< body_clear_distance(): the same for every crossing
    bool m_lenient = false; // feature_reach: a channel that cannot be printed gets the half base

    std::vector<std::vector<Zone>> m_zones; // per strand
    std::vector<ChannelPlan> m_channels;
    std::vector<double> m_first_half; // channel first half per (sliding) crossing
    std::vector<int> m_channel_dir;   // its long half's direction once chosen (0: not yet)
    struct SlideRoom {
        int crossing, dir; ///< towards increasing (+1) or decreasing arc length on the slider
        double room;
    };
    std::vector<SlideRoom> m_slide_room;  // FeatureReach::slide_room of the slider drops
    std::vector<double> m_channel_height; // channel clear height per (sliding) crossing
    int m_fan = -1;                       // part fan now (percent; -1: not set yet)
    std::vector<Run> m_runs;
    Toolpath m_out;

    // Emission state.
    MoveEmitter m_em{m_out, m_proc};

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(m_design.file, "", what);
    }

    Vec2 to_bed(Vec2 p) const { return m_out.placement.to_bed(p); }

    void place_on_bed() {
        const presets::Printer& pr = m_pre.printer;
        Box2 b = m_graph.bounds();
        Placement& pl = m_out.placement;
        pl.centre = {(b.x_min + b.x_max) / 2, (b.y_min + b.y_max) / 2};
        pl.target = m_design.placement.center_mm.value_or(
            Vec2{(pr.bed_x.min + pr.bed_x.max) / 2, (pr.bed_y.min + pr.bed_y.max) / 2});
        pl.rotation_rad = m_design.placement.rotation_deg * PI / 180.0;
        Box2 bed = Box2::empty();
        for (const auto& s : m_graph.strands)
            for (const auto& p : s.points)
                bed.expand(to_bed(p));
        double hw = m_w / 2;
        if (bed.x_min - hw < pr.bed_x.min || bed.x_max + hw > pr.bed_x.max ||
            bed.y_min - hw < pr.bed_y.min || bed.y_max + hw > pr.bed_y.max)
            fail("the design does not fit on the bed of " + pr.name + ": placed, it spans x " +
                 format_fixed(bed.x_min - hw, 2) + " .. " + format_fixed(bed.x_max + hw, 2) +
                 ", y " + format_fixed(bed.y_min - hw, 2) + " .. " +
                 format_fixed(bed.y_max + hw, 2) + " mm (strand width included); the bed is x " +
                 format_fixed(pr.bed_x.min, 1) + " .. " + format_fixed(pr.bed_x.max, 1) + ", y " +
                 format_fixed(pr.bed_y.min, 1) + " .. " + format_fixed(pr.bed_y.max, 1) +
                 " mm (use \"placement\" to move or rotate it, or make it smaller)");
    }

    Occ occ_kind(const Crossing& c, int side) const {
        if (c.type == ConnectionType::Fused)
            return Occ::Fused;
        return c.slider == side ? Occ::Over : Occ::Under;
    }

    /// The channel's first half and clear height at crossing c. Its underside, a straight
    /// line from the apex (clear height H above the bottom strand) down to the feet, must clear
    /// the lifted strand's top by channel_clearance_mm over the whole length where the slider
    /// overlaps the channel: a_min(H) = (H + h) s / (H - gap - h - clearance). The paper's
    /// height (channel_height_mm) and half base stay where they fit; else the height grows (up
    /// to channel_max_height_mm) before the base does (up to channel_max_growth x the half base),
    /// so the channel's footprint stays small.
    struct ChannelShape {
        double a1 = 0, height = 0;
    };
    ChannelShape channel_shape(const Crossing& c) const {
        // The legs are straight chords of the (possibly curved) bottom strand: the slider
        // crosses each chord at an angle of its own, smaller than the tangents' where the
        // strands curve. Two passes: the shape at the tangent angle, then at the smaller of
        // the chord angles of that shape's legs.
        double angle_used = c.angle_deg;
        ChannelShape sh = channel_shape_at(c, angle_used, body_floor(angle_used));
        for (int pass = 0; pass < 2; ++pass) {
            const int bottom = 1 - c.slider;
            const Strand& bs = m_graph.strands[c.strand[bottom]];
            const Vec2 t = m_graph.strands[c.strand[c.slider]].tangent_at(c.s[c.slider]);
            double angle = c.angle_deg;
            for (double reach : {sh.a1, sh.a1 * (1 + m_proc.channel_extension)})
                for (int dir : {-1, 1}) {
                    Vec2 chord = bs.point_at(c.s[bottom] + dir * reach) - c.pos;
                    double l = norm(chord);
                    if (!(l > 0))
                        continue;
                    double cs = std::min(1.0, std::abs(dot(chord, t)) / l);
                    angle = std::min(angle, std::acos(cs) * 180.0 / PI);
                }
            if (angle >= c.angle_deg - 1e-9)
                break;
            angle_used = angle;
            sh = channel_shape_at(c, angle_used, body_floor(angle_used));
        }
        // The floor assumed a straight slider; a curved one may bend towards a foot.
        if (m_proc.channel_clear_nozzle_body) {
            const double cap = m_proc.channel_max_growth * m_proc.channel_half_base_mm;
            double a = sh.a1;
            while (!feet_clear_body(c, a) && a + 0.02 <= cap)
                a += 0.02;
            if (a > sh.a1)
                sh = channel_shape_at(c, angle_used, a);
        }
        return sh;
    }

    /// The smallest horizontal distance from a channel's foot to its slider's centre line at
    /// which the nozzle's body, landing on the foot at h, clears the lifted slider: its round
    /// bead's centre lies gap + h - w/2 above the tip.
    double body_clear_distance() const { return m_body_clear; }
    /// The first half that keeps a channel's feet that far from a straight slider crossing at
    /// angle_deg (0 where the process does not ask for it).
    double body_floor(double angle_deg) const {
        if (!m_proc.channel_clear_nozzle_body)
            return 0.0;
        return body_clear_distance() / std::sin(angle_deg * PI / 180.0);
    }
    /// Whether all four possible feet (either half on either side) of a channel of first half
    /// a at crossing c lie that far from the slider's own polyline.
    bool feet_clear_body(const Crossing& c, double a) const {
        const int bottom = 1 - c.slider;
        const Strand& bs = m_graph.strands[c.strand[bottom]];
        const Strand& sl = m_graph.strands[c.strand[c.slider]];
        const double need = body_clear_distance() - 1e-9;
        const double window = 2 * a * (1 + m_proc.channel_extension) + 2 * m_w;
        for (double reach : {a, a * (1 + m_proc.channel_extension)})
            for (int dir : {-1, 1}) {
                Vec2 foot = bs.point_at(c.s[bottom] + dir * reach);
                if (distance_to_strand(sl, c.s[c.slider], window, foot) < need)
                    return false;
            }
        return true;
    }
    /// Distance from p to the part of strand st within `window` of arc length s0.
    static double distance_to_strand(const Strand& st, double s0, double window, Vec2 p) {
        double best = 1e300;
        const std::size_t n = st.segment_count();
        if (n == 0)
            return norm(p - st.point_at(s0));
        auto seg_dist = [&](std::size_t i) {
            Vec2 a = st.points[i], b = st.points[(i + 1) % st.points.size()];
            Vec2 d = b - a;
            double l2 = dot(d, d);
            double t = l2 > 0 ? std::clamp(dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
            best = std::min(best, norm(p - (a + t * d)));
        };
        if (st.closed && 2 * window >= st.length) {
            for (std::size_t i = 0; i < n; ++i)
                seg_dist(i);
            return best;
        }
        // Segments whose arc range meets [s0 - window, s0 + window] (wrapping if closed).
        auto segment_at = [&](double arc) {
            if (st.closed)
                arc = std::fmod(std::fmod(arc, st.length) + st.length, st.length);
            arc = std::clamp(arc, 0.0, st.length);
            auto it = std::upper_bound(st.s.begin(), st.s.end(), arc);
            std::size_t i =
                it == st.s.begin() ? 0 : static_cast<std::size_t>(it - st.s.begin()) - 1;
            return std::min(i, n - 1);
        };
        std::size_t i = segment_at(s0 - window), last = segment_at(s0 + window);
        for (std::size_t k = 0; k <= n; ++k) {
            seg_dist(i);
            if (i == last)
                break;
            i = (i + 1) % n;
        }
        return best;
    }

    ChannelShape channel_shape_at(const Crossing& c, double angle_deg, double a_floor) const {
        const double g = m_proc.lift_gap_mm, cl = m_proc.channel_clearance_mm;
        const double s = footprint_half(m_w, angle_deg);
        const double need = g + m_h + cl; // H must exceed this
        auto a_min = [&](double H) { return (H + m_h) * s / (H - need); };
        // Height for a given first half a > s: H = (a (g + h + cl) + h s) / (a - s).
        auto height_for = [&](double a) { return (a * need + m_h * s) / (a - s); };
        // The nozzle lands on each foot at h: its body (tip and cone) must clear the lifted
        // slider beside it (a_floor, from body_floor), so the base starts there.
        const double base = std::max(m_proc.channel_half_base_mm, a_floor);
        const double a_cap = m_proc.channel_max_growth * m_proc.channel_half_base_mm;
        // Both refusals below name the crossing, its strands and its angle the same way.
        const std::string crossing_at =
            "crossing " + std::to_string(c.id) + " at " + format_point(c.pos) + " (" +
            m_graph.strands[c.strand[0]].id + " x " + m_graph.strands[c.strand[1]].id +
            ") crosses at " + format_fixed(angle_deg, 1) + " degrees";
        if (a_floor > a_cap + EPS)
            fail(crossing_at +
                 ", too shallow for a channel: the nozzle's body, landing on its feet, "
                 "would touch the slider unless its first half were " +
                 mm(a_floor) + " (at most " + mm(a_cap) +
                 ", channel_max_growth); make it fused or cross more steeply");
        const double H0 = m_proc.channel_height_mm, Hmax = m_proc.channel_max_height_mm;
        ChannelShape sh;
        if (H0 > need && a_min(H0) <= base) {
            sh = {base, H0};
        } else if (base > s && height_for(base) <= Hmax) {
            sh = {base, std::max(H0, height_for(base))};
        } else if (Hmax > need && a_min(Hmax) <= a_cap) {
            sh = {std::max(base, a_min(Hmax)), Hmax};
        } else {
            fail(crossing_at + " (against the channel's legs), too shallow for a channel: even " +
                 mm(Hmax) + " high (channel_max_height_mm) its first half would need " +
                 mm(Hmax > need ? a_min(Hmax) : 1e9) + " (at most " + mm(a_cap) +
                 ") to clear the slider by " + mm(cl) + "; make it fused or cross more steeply");
        }
        return sh;
    }

    void build_zones() {
        plan_zones();
        for (std::size_t si = 0; si < m_graph.strands.size(); ++si)
            validate_zones(static_cast<int>(si));
    }

    /// Lift, weld and channel zones of every strand, channel shapes and their long sides.
    void plan_zones() {
        m_zones.assign(m_graph.strands.size(), {});
        for (std::size_t si = 0; si < m_graph.strands.size(); ++si) {
            for (auto [ci, side] : m_graph.along[si]) {
                const Crossing& c = m_graph.crossings[ci];
                double s = c.s[side];
                double fp = footprint_half(m_w, c.angle_deg);
                Zone z;
                z.crossing = ci;
                z.kind = occ_kind(c, side);
                if (z.kind == Occ::Over) {
                    double hold = fp + m_proc.lift_margin_mm;
                    z.plateau_lo = s - hold;
                    z.plateau_hi = s + hold;
                    z.lo = z.plateau_lo - m_proc.lift_ramp_mm;
                    z.hi = z.plateau_hi + m_proc.lift_ramp_mm;
                    z.z = m_bed + m_proc.lift_gap_mm + m_h;
                    z.what = "the lift-over of crossing " + std::to_string(c.id);
                } else if (z.kind == Occ::Fused) {
                    double hold = fp;
                    z.plateau_lo = s - hold;
                    z.plateau_hi = s + hold;
                    double ramp = m_proc.fused_lift_mm > 0 ? m_proc.lift_ramp_mm : 0.0;
                    z.lo = z.plateau_lo - ramp;
                    z.hi = z.plateau_hi + ramp;
                    z.z = m_proc.fused_lift_mm > 0 ? m_bed + m_proc.fused_lift_mm : -1;
                    z.what = "fused crossing " + std::to_string(c.id);
                } else {
                    continue; // channels below, once their direction is known
                }
                m_zones[si].push_back(z);
            }
        }
        m_first_half.assign(m_graph.crossings.size(), 0.0);
        m_channel_dir.assign(m_graph.crossings.size(), 0);
        m_channel_height.assign(m_graph.crossings.size(), 0.0);
        for (std::size_t ci = 0; ci < m_graph.crossings.size(); ++ci)
            if (m_graph.crossings[ci].type == ConnectionType::Sliding) {
                ChannelShape sh{m_proc.channel_half_base_mm, m_proc.channel_height_mm};
                try {
                    sh = channel_shape(m_graph.crossings[ci]);
                } catch (const InputError&) {
                    if (!m_lenient)
                        throw;
                }
                m_first_half[ci] = sh.a1;
                m_channel_height[ci] = sh.height;
            }
        // Channels: the extended half goes to the side with more room.
        for (std::size_t si = 0; si < m_graph.strands.size(); ++si)
            for (std::size_t k = 0; k < m_graph.along[si].size(); ++k) {
                auto [ci, side] = m_graph.along[si][k];
                const Crossing& c = m_graph.crossings[ci];
                if (occ_kind(c, side) != Occ::Under)
                    continue;
                ChannelPlan ch;
                ch.crossing = ci;
                ch.s = c.s[side];
                ch.a1 = m_first_half[ci];
                ch.a2 = ch.a1 * (1 + m_proc.channel_extension);
                int strand = static_cast<int>(si);
                switch (long_side(strand)) {
                case presets::ChannelSide::Forward:
                    ch.dir = 1;
                    break;
                case presets::ChannelSide::Backward:
                    ch.dir = -1;
                    break;
                case presets::ChannelSide::MoreRoom:
                    // Forward on a tie (a uniform grid): every gap then holds one long half.
                    ch.dir = room(strand, k, +1) >= room(strand, k, -1) - EPS ? 1 : -1;
                    break;
                }
                m_channel_dir[ci] = ch.dir;
                add_channel(strand, ch);
            }
        std::sort(
            m_channels.begin(), m_channels.end(),
            [](const ChannelPlan& a, const ChannelPlan& b) { return a.crossing < b.crossing; });
    }

    /// The pattern's own choice of the long side for channels on strand si, if it made one.
    std::optional<presets::ChannelSide> pattern_side(int si) const {
        const int p = m_graph.strands[si].pattern;
        if (p >= 0 && static_cast<std::size_t>(p) < m_design.patterns.size())
            return m_design.patterns[p].channel_long_side;
        return std::nullopt;
    }
    /// Where the long half of the channels on strand si goes.
    presets::ChannelSide long_side(int si) const {
        return pattern_side(si).value_or(m_proc.channel_long_side);
    }

    /// Records a channel and the stretch of its bottom strand it occupies.
    void add_channel(int si, const ChannelPlan& ch) {
        m_channels.push_back(ch);
        Zone z;
        z.crossing = ch.crossing;
        z.kind = Occ::Under;
        double back = ch.dir > 0 ? ch.a1 : ch.a2, fwd = ch.dir > 0 ? ch.a2 : ch.a1;
        z.lo = ch.s - back - m_w / 2;
        z.hi = ch.s + fwd + m_w / 2;
        z.what = "the channel of crossing " + std::to_string(m_graph.crossings[ch.crossing].id);
        m_zones[si].push_back(z);
    }

    /// How far the zone of occurrence (ci, side) reaches along its strand towards a crossing
    /// in direction `towards` (+1: forward along the strand) from it.
    double occurrence_reach(int ci, int side, int towards) const {
        const Crossing& c = m_graph.crossings[ci];
        double fp = footprint_half(m_w, c.angle_deg);
        switch (occ_kind(c, side)) {
        case Occ::Over:
            return fp + m_proc.lift_margin_mm + m_proc.lift_ramp_mm;
        case Occ::Fused:
            return fp + (m_proc.fused_lift_mm > 0 ? m_proc.lift_ramp_mm : 0.0);
        case Occ::Under: // its shorter half until its long side is chosen
            return m_first_half[ci] *
                       (m_channel_dir[ci] == towards ? 1 + m_proc.channel_extension : 1.0) +
                   m_w / 2;
        }
        return 0;
    }

    /// Free arc length on strand si from its k-th crossing in direction dir up to the zone of
    /// the neighbouring crossing (or the strand's end).
    double room(int si, std::size_t k, int dir) const {
        const Strand& st = m_graph.strands[si];
        const auto& along = m_graph.along[si];
        double s = m_graph.crossings[along[k].first].s[along[k].second];
        std::size_t n = along.size();
        bool has_next = st.closed ? n > 1 : (dir > 0 ? k + 1 < n : k > 0);
        if (!has_next) // an open end keeps its anchor on the bed
            return st.closed ? st.length : (dir > 0 ? st.length - s : s) - m_proc.anchor_mm;
        std::size_t j = dir > 0 ? (k + 1) % n : (k + n - 1) % n;
        double t = m_graph.crossings[along[j].first].s[along[j].second];
        double d = dir > 0 ? t - s : s - t;
        if (st.closed && d <= 0)
            d += st.length;
        return d - occurrence_reach(along[j].first, along[j].second, -dir);
    }

    /// A zone near an end of open strand st (index si): at which end (the start where it
    /// comes within `margin` of it), how much strand it needs past its crossing on that side
    /// (its reach plus `margin`), and how much the strand has there.
    struct EndRoom {
        bool start;
        double need, have;
    };
    EndRoom end_room(const Strand& st, int si, const Zone& z, double margin) const {
        const Crossing& c = m_graph.crossings[z.crossing];
        const double at = c.strand[0] == si ? c.s[0] : c.s[1];
        const bool start = z.lo < margin - EPS;
        return {start, (start ? at - z.lo : z.hi - at) + margin, start ? at : st.length - at};
    }

    /// What would help two overlapping zones on one strand, given what they are: only the
    /// changes that shorten one of them (or the spacing).
    std::string too_close_advice(int si, const Zone& a, const Zone& b) const {
        std::vector<std::string> ways{"increase the spacing"};
        auto any = [&](Occ k) { return a.kind == k || b.kind == k; };
        if (!(a.kind == Occ::Fused && b.kind == Occ::Fused))
            ways.push_back("make one of them fused");
        if (any(Occ::Over))
            ways.push_back("shorten lift_ramp_mm or lift_margin_mm");
        if (any(Occ::Fused) && m_proc.fused_lift_mm > 0)
            ways.push_back("set fused_lift_mm to 0 (no ramps at fused crossings)");
        if (any(Occ::Under)) {
            // A channel's base grows where its height cannot keep the clearance over the
            // slider: a taller channel has a shorter base.
            // Its feet also keep the nozzle's body off the slider: a lower slider lets them
            // come closer.
            bool grown = false, body = false;
            for (const Zone* z : {&a, &b})
                if (z->kind == Occ::Under) {
                    const double floor = body_floor(m_graph.crossings[z->crossing].angle_deg) - EPS;
                    const double a1 = m_first_half[z->crossing];
                    grown |= a1 > std::max(m_proc.channel_half_base_mm, floor) + EPS;
                    body |= m_proc.channel_clear_nozzle_body && a1 >= floor &&
                            floor > m_proc.channel_half_base_mm;
                }
            if (grown)
                ways.push_back("raise channel_max_height_mm (a taller channel needs a shorter "
                               "base to clear the slider)");
            if (body)
                ways.push_back("lower lift_gap_mm (the nozzle's body, landing on a channel's "
                               "foot, then clears the slider nearer to it)");
            ways.push_back("lower channel_half_base_mm or channel_extension");
            if (long_side(si) != presets::ChannelSide::MoreRoom)
                ways.push_back(pattern_side(si) ? "let the pattern's channel_long_side be "
                                                  "\"more_room\""
                                                : "let channel_long_side be \"more_room\"");
        }
        std::string out;
        for (std::size_t i = 0; i < ways.size(); ++i)
            out += (i == 0 ? "" : i + 1 == ways.size() ? " or " : ", ") + ways[i];
        return out;
    }

    void validate_zones(int si) {
        const Strand& st = m_graph.strands[si];
        auto& zs = m_zones[si];
        std::sort(zs.begin(), zs.end(), [](const Zone& a, const Zone& b) {
            return std::tie(a.lo, a.hi, a.crossing) < std::tie(b.lo, b.hi, b.crossing);
        });
        auto pos_of = [&](const Zone& z) { return m_graph.crossings[z.crossing].pos; };
        auto id_of = [&](const Zone& z) { return m_graph.crossings[z.crossing].id; };
        if (!st.closed) {
            for (const Zone& z : zs)
                if (z.lo < -EPS || z.hi > st.length + EPS) {
                    const auto [start, need, have] = end_room(st, si, z, 0.0);
                    fail("crossing " + std::to_string(id_of(z)) + " at " + format_point(pos_of(z)) +
                         " is too close to the " + (start ? "start" : "end") + " of strand " +
                         st.id + " for " + z.what + ": it needs " + mm(need) +
                         " of strand on that side, the strand has " + mm(std::max(0.0, have)) +
                         "; let the strand run further past it (e.g. overhang_mm)");
                }
            // Anchors: an open strand lies on the bed for anchor_mm at each end before it
            // climbs (a lift-over, a fused lift) or carries a channel's foot, so it holds to
            // the bed first and the channel is not built on a loose end.
            const double anchor = m_proc.anchor_mm;
            for (const Zone& z : zs) {
                const bool climbs = z.kind != Occ::Fused || z.z > 0;
                if (!climbs || (z.lo >= anchor - EPS && z.hi <= st.length - anchor + EPS))
                    continue;
                const auto [start, need, have] = end_room(st, si, z, anchor);
                const double on_bed = std::max(0.0, start ? z.lo : st.length - z.hi);
                fail("strand " + st.id + " lies on the bed for only " + mm(on_bed) + " at its " +
                     (start ? "start" : "end") + " before " + z.what + " at " +
                     format_point(pos_of(z)) + "; it needs anchor_mm = " + mm(anchor) +
                     " there to hold to the bed: let it run " + mm(need - have) +
                     " further past the crossing (overhang_mm), or lower anchor_mm");
            }
        }
        std::size_t n = zs.size();
        for (std::size_t i = 0; i < n; ++i) {
            std::size_t j = i + 1;
            double shift = 0;
            if (j == n) {
                if (!st.closed || n < 2)
                    break;
                j = 0;
                shift = st.length;
            }
            const Zone& a = zs[i];
            const Zone& b = zs[j];
            bool overlap = b.lo + shift < a.hi - EPS;
            bool both_lifts = a.kind == Occ::Over && b.kind == Occ::Over;
            if (overlap && !both_lifts && a.crossing != b.crossing)
                fail("crossings " + std::to_string(id_of(a)) + " at " + format_point(pos_of(a)) +
                     " and " + std::to_string(id_of(b)) + " at " + format_point(pos_of(b)) +
                     " are too close along strand " + st.id + ": " + a.what + " and " + b.what +
                     " overlap by " + mm(a.hi - b.lo - shift) + " (" + too_close_advice(si, a, b) +
                     ")");
        }
        // Lift zones of a closed strand overlapping themselves around the loop, or longer
        // than the strand, are also too close; covered by the pairwise check above.
    }

    void build_runs() {
        for (std::size_t si = 0; si < m_graph.strands.size(); ++si) {
            const Strand& st = m_graph.strands[si];
            struct O {
                double s;
                Occ k;
            };
            std::vector<O> occ;
            for (auto [ci, side] : m_graph.along[si])
                occ.push_back(
                    {m_graph.crossings[ci].s[side], occ_kind(m_graph.crossings[ci], side)});
            bool any_over = false, any_under = false;
            for (const O& o : occ) {
                any_over = any_over || o.k == Occ::Over;
                any_under = any_under || o.k == Occ::Under;
            }
            int whole_phase = any_over ? 2 : 1;
            if (!(any_over && any_under)) {
                if (!st.closed) {
                    m_runs.push_back({static_cast<int>(si), 0.0, st.length, whole_phase});
                } else {
                    double start =
                        largest_gap_mid(st, occ.empty() ? std::vector<double>{} : arcs_of(occ));
                    m_runs.push_back({static_cast<int>(si), start, start + st.length, whole_phase});
                }
                continue;
            }
            // Cut between an Over and an Under occurrence, in the largest gap between them.
            std::vector<double> cuts;
            std::size_t n = occ.size();
            std::vector<std::size_t> idx; // non-fused occurrences
            for (std::size_t i = 0; i < n; ++i)
                if (occ[i].k != Occ::Fused)
                    idx.push_back(i);
            std::size_t m = idx.size();
            std::size_t pairs = st.closed ? m : m - 1;
            for (std::size_t q = 0; q < pairs; ++q) {
                std::size_t i = idx[q], j = idx[(q + 1) % m];
                if (occ[i].k == occ[j].k)
                    continue;
                // The joint goes in the middle of the widest stretch of free strand between
                // the zones of consecutive crossings.
                double best_gap = -1e300, best_mid = 0;
                std::size_t k = i;
                while (k != j) {
                    std::size_t k1 = (k + 1) % n;
                    double a = occ[k].s, b = occ[k1].s;
                    if (b <= a)
                        b += st.length;
                    double lo = a + zone_reach(static_cast<int>(si), occ[k].s, +1);
                    double hi = b - zone_reach(static_cast<int>(si), occ[k1].s, -1);
                    if (hi - lo > best_gap) {
                        best_gap = hi - lo;
                        best_mid = std::fmod((lo + hi) / 2, st.length);
                    }
                    k = k1;
                }
                check_cut(static_cast<int>(si), best_mid);
                cuts.push_back(best_mid);
            }
            std::sort(cuts.begin(), cuts.end());
            std::vector<std::pair<double, double>> pieces;
            if (!st.closed) {
                double prev = 0;
                for (double c : cuts) {
                    pieces.push_back({prev, c});
                    prev = c;
                }
                pieces.push_back({prev, st.length});
            } else {
                for (std::size_t q = 0; q < cuts.size(); ++q) {
                    double a = cuts[q], b = cuts[(q + 1) % cuts.size()];
                    if (b <= a)
                        b += st.length;
                    pieces.push_back({a, b});
                }
            }
            for (auto [a, b] : pieces) {
                int phase = 1;
                for (const O& o : occ)
                    for (double shift : {0.0, st.length})
                        if (o.k == Occ::Over && o.s + shift > a && o.s + shift < b)
                            phase = 2;
                m_runs.push_back({static_cast<int>(si), a, b, phase});
            }
        }
    }

    /// How far the zones of the crossing at arc position s reach in direction dir.
    double zone_reach(int si, double s, int dir) const {
        double reach = 0;
        for (const Zone& z : m_zones[si]) {
            double c = m_graph.crossings[z.crossing].s[0];
            double c1 = m_graph.crossings[z.crossing].s[1];
            if (std::abs(c - s) > 1e-9 && std::abs(c1 - s) > 1e-9)
                continue;
            if (!(z.lo <= s + 1e-9 && z.hi >= s - 1e-9))
                continue;
            reach = std::max(reach, dir > 0 ? z.hi - s : s - z.lo);
        }
        return reach;
    }

    template <class T> static std::vector<double> arcs_of(const std::vector<T>& occ) {
        std::vector<double> v;
        for (const auto& o : occ)
            v.push_back(o.s);
        return v;
    }

    static double largest_gap_mid(const Strand& st, const std::vector<double>& arcs) {
        if (arcs.empty())
            return 0.0;
        double best = -1, mid = 0;
        for (std::size_t i = 0; i < arcs.size(); ++i) {
            double a = arcs[i], b = i + 1 < arcs.size() ? arcs[i + 1] : arcs[0] + st.length;
            if (b - a > best) {
                best = b - a;
                mid = std::fmod((a + b) / 2, st.length);
            }
        }
        return mid;
    }

    void check_cut(int si, double s) const {
        const Strand& st = m_graph.strands[si];
        for (const Zone& z : m_zones[si])
            for (double shift : {-st.length, 0.0, st.length})
                if (s + shift > z.lo - m_w && s + shift < z.hi + m_w)
                    fail("strand " + st.id +
                         " must be printed in two pieces (it lies on top at "
                         "one sliding crossing and below at the next), but there is no room "
                         "for the joint between crossing " +
                         std::to_string(m_graph.crossings[z.crossing].id) + " at " +
                         format_point(m_graph.crossings[z.crossing].pos) +
                         " and its neighbour; increase the spacing");
    }

    // ---- emission ----

    /// Lift zones of one run, sorted by start, for height queries along the strand.
    struct ActiveZones {
        std::vector<const Zone*> zones; // sorted by lo
        double max_len = 0;
    };

    /// Nozzle height at arc length s (in [0, L) for closed strands): the highest lift profile
    /// of the zones around s, else the strand height.
    double profile_z(const Strand& st, double s, const ActiveZones& az) const {
        double z = m_bed;
        for (double shift : {0.0, st.length, -st.length}) {
            if (!st.closed && shift != 0.0)
                continue;
            double t = s + shift; // zones are stored in [lo, hi] around their crossing's s
            auto first = std::lower_bound(az.zones.begin(), az.zones.end(), t - az.max_len,
                                          [](const Zone* zn, double v) { return zn->lo < v; });
            for (auto it = first; it != az.zones.end() && (*it)->lo < t; ++it) {
                const Zone* zn = *it;
                if (t >= zn->hi)
                    continue;
                double zz;
                if (t >= zn->plateau_lo && t <= zn->plateau_hi)
                    zz = zn->z;
                else if (t < zn->plateau_lo)
                    zz = m_bed + (zn->z - m_bed) * (t - zn->lo) / (zn->plateau_lo - zn->lo);
                else
                    zz = m_bed + (zn->z - m_bed) * (zn->hi - t) / (zn->hi - zn->plateau_hi);
                z = std::max(z, zz);
            }
        }
        return z;
    }

    void set_fan(double percent) {
        int p = static_cast<int>(std::lround(percent));
        if (p == m_fan)
            return;
        m_em.command(fan_command(percent));
        m_fan = p;
    }

    void extrude_to(Vec3 to, double feed, Role role) {
        Vec3 from = m_em.pos();
        double len = std::hypot(std::hypot(to.x - from.x, to.y - from.y), to.z - from.z);
        bool in_air = std::max(to.z, from.z) > m_bed + 1e-6;
        // The part fan cools what bridges in the air (lifted stretches, channels) and stays at
        // the base setting on the bed and at fused crossings, where the strand must weld.
        set_fan(in_air || role == Role::Channel ? m_proc.bridge_fan_percent : m_proc.fan_percent);
        double e = len * strand_area_mm2(m_w, m_h, in_air) / m_ef_area;
        m_em.extrude(to, e, feed, role);
        m_out.filament_mm += e;
        m_out.max_z_mm = std::max(m_out.max_z_mm, to.z);
        m_out.extrusion_bounds.expand({from.x, from.y});
        m_out.extrusion_bounds.expand({to.x, to.y});
    }

    std::vector<Vec3> run_path(const Run& r, const std::vector<char>& printed) {
        const Strand& st = m_graph.strands[r.strand];
        ActiveZones az;
        std::vector<const Zone*>& active = az.zones;
        for (const Zone& z : m_zones[r.strand]) {
            if (z.z < 0)
                continue;
            if (z.kind == Occ::Fused) {
                const Crossing& c = m_graph.crossings[z.crossing];
                int other_side = c.strand[0] == r.strand ? 1 : 0;
                if (c.strand[0] == c.strand[1])
                    other_side = 0;
                if (!printed[2 * z.crossing + other_side])
                    continue; // printed first: it is the bottom, no lay-on lift
            }
            active.push_back(&z);
            az.max_len = std::max(az.max_len, z.hi - z.lo);
        }
        std::sort(active.begin(), active.end(),
                  [](const Zone* a, const Zone* b) { return a->lo < b->lo; });
        std::vector<double> ss = {r.s0, r.s1};
        for (std::size_t k = 0; k < st.points.size(); ++k)
            for (double shift : {-st.length, 0.0, st.length, 2 * st.length})
                if ((st.closed || shift == 0.0) && st.s[k] + shift > r.s0 && st.s[k] + shift < r.s1)
                    ss.push_back(st.s[k] + shift);
        for (const Zone* z : active)
            for (double b : {z->lo, z->plateau_lo, z->plateau_hi, z->hi})
                for (double shift : {-st.length, 0.0, st.length, 2 * st.length})
                    if ((st.closed || shift == 0.0) && b + shift > r.s0 && b + shift < r.s1)
                        ss.push_back(b + shift);
        std::sort(ss.begin(), ss.end());
        ss.erase(std::unique(ss.begin(), ss.end(),
                             [](double a, double b) { return std::abs(a - b) < 1e-7; }),
                 ss.end());
        std::vector<Vec3> pts;
        for (double s : ss) {
            Vec2 p = to_bed(st.point_at(s));
            double sm = st.closed ? std::fmod(s, st.length) : s;
            if (sm < 0)
                sm += st.length; // a lap reaching back before the loop's start
            double z = profile_z(st, sm, az);
            pts.push_back({p.x, p.y, z});
        }
        return pts;
    }

    static double dist2(Vec3 a, Vec3 b) {
        return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y);
    }

    void emit() {
        const presets::Printer& pr = m_pre.printer;
        m_out.extrusion_bounds = Box2::empty();
        m_out.start_position = pr.position_after_start;
        m_em.start_at(m_out.start_position);
        std::size_t points = 0;
        for (const auto& s : m_graph.strands)
            points += s.points.size();
        // Moves: polyline vertices, ~5 per crossing occurrence (ramps), ~8 per channel.
        m_out.moves.reserve(points + 20 * m_graph.crossings.size() + 8 * m_runs.size());
        std::vector<char> printed(2 * m_graph.crossings.size(), 0);
        if (m_proc.fan_percent > 0)
            set_fan(m_proc.fan_percent);
        for (int phase : {1, 2}) {
            std::vector<std::size_t> todo;
            for (std::size_t i = 0; i < m_runs.size(); ++i)
                if (m_runs[i].phase == phase)
                    todo.push_back(i);
            std::vector<char> done(todo.size(), 0);
            for (std::size_t count = 0; count < todo.size(); ++count) {
                // Greedy: the run whose nearer end is closest to the nozzle.
                std::size_t best = 0;
                bool best_rev = false;
                double best_d = std::numeric_limits<double>::infinity();
                for (std::size_t q = 0; q < todo.size(); ++q) {
                    if (done[q])
                        continue;
                    const Run& r = m_runs[todo[q]];
                    const Strand& st = m_graph.strands[r.strand];
                    Vec2 a = to_bed(st.point_at(r.s0)), b = to_bed(st.point_at(r.s1));
                    double da = dist2(m_em.pos(), {a.x, a.y, 0}),
                           db = dist2(m_em.pos(), {b.x, b.y, 0});
                    bool can_reverse = !st.closed || std::abs(r.s1 - r.s0 - st.length) > EPS;
                    if (da < best_d - 1e-9) {
                        best_d = da;
                        best = q;
                        best_rev = false;
                    }
                    if (can_reverse && db < best_d - 1e-9) {
                        best_d = db;
                        best = q;
                        best_rev = true;
                    }
                }
                done[best] = 1;
                const Run& r = m_runs[todo[best]];
                std::vector<Vec3> pts = run_path(r, printed);
                if (best_rev)
                    std::reverse(pts.begin(), pts.end());
                m_em.travel_to(pts.front());
                Role role = phase == 1 ? Role::BottomStrand : Role::TopStrand;
                m_out.paths.push_back(
                    {m_out.moves.size(), role, "strand " + m_graph.strands[r.strand].id});
                for (std::size_t k = 1; k < pts.size(); ++k)
                    extrude_to(pts[k], m_proc.strand_feed_mm_per_min, role);
                m_out.paths.back().end = m_out.moves.size();
                ++m_out.runs;
                mark_printed(r, printed);
            }
        }
        emit_channels();
        // Leave the nozzle retracted and clear of the part for the end G-code.
        m_em.park(pr.limit_z.max);
    }

    void mark_printed(const Run& r, std::vector<char>& printed) const {
        const Strand& st = m_graph.strands[r.strand];
        for (auto [ci, side] : m_graph.along[r.strand]) {
            double s = m_graph.crossings[ci].s[side];
            for (double shift : {0.0, st.length})
                if (s + shift >= r.s0 && s + shift <= r.s1)
                    printed[2 * ci + side] = 1;
        }
    }

    /// Cut strands are joined with a lap, not butted against a cold end: where a strand is
    /// printed in pieces, the piece printed later (the one that lifts over a crossing, phase 2)
    /// runs on over the end of the earlier one by joint_overlap_mm, laid onto it at the bed
    /// height like a fused crossing, within the free strand around the cut (it stops half a
    /// strand width short of the nearest crossing's zone; at least w / 2 long, as cuts lie a
    /// width from every zone).
    void add_laps() {
        const double want = m_proc.joint_overlap_mm;
        if (want <= 0)
            return;
        for (Run& r : m_runs) {
            if (r.phase != 2)
                continue;
            const Strand& st = m_graph.strands[r.strand];
            const bool whole = st.closed && std::abs(r.s1 - r.s0 - st.length) < EPS;
            if (whole || (!st.closed && r.s0 <= EPS && r.s1 >= st.length - EPS))
                continue; // printed in one piece
            // Room from a cut at arc length c to half a width short of the nearest zone in
            // direction dir (the cut lies at least a width from every zone: >= w / 2).
            auto room = [&](double c, int dir) {
                double best = st.closed ? st.length : (dir > 0 ? st.length - c : c);
                for (const Zone& z : m_zones[r.strand])
                    for (double shift : {-st.length, 0.0, st.length, 2 * st.length}) {
                        if (!st.closed && shift != 0.0)
                            continue;
                        const double d = dir > 0 ? z.lo + shift - c : c - (z.hi + shift);
                        if (d > -EPS)
                            best = std::min(best, d);
                    }
                return std::max(0.0, best - m_w / 2);
            };
            const bool cut_at_start = st.closed || r.s0 > EPS;
            const bool cut_at_end = st.closed || r.s1 < st.length - EPS;
            if (cut_at_start)
                r.s0 -= std::min(want, room(r.s0, -1));
            if (cut_at_end)
                r.s1 += std::min(want, room(r.s1, +1));
        }
    }

    /// A slider stays lifted from one sliding crossing to the next (its plateaus joined) when
    /// nothing lies between them on its strand (no fused crossing, no channel it carries, no
    /// cut, which only falls between a lift and a channel) and the span is at most
    /// max_lifted_span_mm: it never drops to the bed between two crossings, where its bumps
    /// would catch on the next bottom strand. Runs after the cuts are placed.
    /// Where it cannot (something between, or too long a span), the drop is recorded in
    /// Toolpath::slider_drops.
    void keep_sliders_lifted() {
        for (std::size_t si = 0; si < m_zones.size(); ++si) {
            auto& zs = m_zones[si];
            std::sort(zs.begin(), zs.end(),
                      [](const Zone& a, const Zone& b) { return a.lo < b.lo; });
            std::vector<Zone> out;
            std::size_t last_over = out.max_size(); // index in out of the last lift-over
            int last_over_index = -1; // its last crossing (joined stretches), an index
            for (const Zone& z : zs) {
                const int id = m_graph.crossings[z.crossing].id;
                if (!out.empty() && out.back().kind == Occ::Over && z.kind == Occ::Over &&
                    z.plateau_lo - out.back().plateau_hi <= m_proc.max_lifted_span_mm) {
                    Zone& a = out.back();
                    a.plateau_hi = std::max(a.plateau_hi, z.plateau_hi);
                    a.hi = std::max(a.hi, z.hi);
                    a.what = "the lifted stretch over crossings " +
                             std::to_string(m_graph.crossings[a.crossing].id) + " to " +
                             std::to_string(id);
                    last_over_index = z.crossing;
                    continue;
                }
                if (z.kind == Occ::Over && last_over < out.size()) {
                    std::string reason;
                    if (out.back().kind == Occ::Over)
                        reason = "its crossings " + mm(z.plateau_lo - out.back().plateau_hi) +
                                 " apart are farther than max_lifted_span_mm (" +
                                 mm(m_proc.max_lifted_span_mm) + ")";
                    else
                        for (std::size_t k = out.size(); k-- > last_over + 1;)
                            reason = zone_between_reason(out[k]); // the first after the lift
                    m_out.slider_drops.push_back({m_graph.strands[si].id,
                                                  m_graph.crossings[last_over_index].id, id,
                                                  reason});
                    // The crossings either side of the drop may slide only until the ramp's
                    // underside, below the bottom strand's top once the ramp has come down
                    // lift_ramp x gap / (gap + h), reaches the bottom strand's footprint.
                    const double catch_at =
                        m_proc.lift_ramp_mm * m_proc.lift_gap_mm / (m_proc.lift_gap_mm + m_h);
                    auto room = [&](int ci, double plateau_edge, int dir) {
                        const Crossing& x = m_graph.crossings[ci];
                        const double s = x.s[x.slider];
                        const double fp = footprint_half(m_w, x.angle_deg);
                        m_slide_room.push_back(
                            {ci, dir, std::max(0.0, dir * (plateau_edge - s) - fp + catch_at)});
                    };
                    room(last_over_index, out[last_over].plateau_hi, +1);
                    room(z.crossing, z.plateau_lo, -1);
                }
                out.push_back(z);
                if (z.kind == Occ::Over) {
                    last_over = out.size() - 1;
                    last_over_index = z.crossing;
                }
            }
            zs = std::move(out);
        }
    }
    /// What a zone between two lift-overs of one slider is, as the reason it comes down there.
    std::string zone_between_reason(const Zone& z) const {
        const std::string id = std::to_string(m_graph.crossings[z.crossing].id);
        return z.kind == Occ::Fused ? "fused crossing " + id + " lies between (it welds there)"
                                    : "it carries the channel of crossing " + id + " between";
    }

    void record_lifts() {
        for (const auto& zs : m_zones)
            for (const Zone& z : zs)
                if (z.kind == Occ::Over) {
                    LiftGeometry l;
                    l.crossing_id = m_graph.crossings[z.crossing].id;
                    l.at = to_bed(m_graph.crossings[z.crossing].pos);
                    l.hold_half_mm = (z.plateau_hi - z.plateau_lo) / 2;
                    l.nozzle_z_mm = z.z;
                    l.bottom_top_z_mm = m_bed;
                    m_out.lifts.push_back(l);
                }
    }

    void emit_channels() {
        if (m_channels.empty())
            return;
        set_fan(m_proc.bridge_fan_percent);
        // Serpentine order in bands across the bed.
        constexpr double BAND = 5.0;
        std::vector<std::size_t> order(m_channels.size());
        std::vector<Vec2> where(m_channels.size());
        for (std::size_t i = 0; i < order.size(); ++i) {
            order[i] = i;
            where[i] = to_bed(m_graph.crossings[m_channels[i].crossing].pos);
        }
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            long ba = std::lround(std::floor(where[a].y / BAND)),
                 bb = std::lround(std::floor(where[b].y / BAND));
            if (ba != bb)
                return ba < bb;
            bool even = (ba % 2) == 0;
            if (where[a].x != where[b].x)
                return even ? where[a].x < where[b].x : where[a].x > where[b].x;
            return a < b;
        });
        for (std::size_t i : order) {
            const ChannelPlan& ch = m_channels[i];
            const double apex_z = m_bed + m_channel_height[ch.crossing] + m_h;
            const Crossing& c = m_graph.crossings[ch.crossing];
            const Strand& st = m_graph.strands[c.strand[1 - c.slider]];
            Vec2 p0 = to_bed(st.point_at(ch.s - ch.dir * ch.a1));
            Vec2 p2 = to_bed(st.point_at(ch.s + ch.dir * ch.a2));
            Vec2 pa = to_bed(c.pos);
            Vec3 start{p0.x, p0.y, m_bed}, apex{pa.x, pa.y, apex_z}, end{p2.x, p2.y, m_bed};
            m_em.travel_to(start);
            m_out.paths.push_back(
                {m_out.moves.size(), Role::Channel, "channel " + std::to_string(c.id)});
            const Strand& slider = m_graph.strands[c.strand[c.slider]];
            const Vec2 t0 = slider.tangent_at(c.s[c.slider]);
            const Vec2 slider_dir = to_bed(c.pos + t0) - to_bed(c.pos);
            for (const Vec3& p : rounded_apex(start, apex, end, slider_dir))
                extrude_to(p, m_proc.channel_feed_mm_per_min, Role::Channel);
            extrude_to(end, m_proc.channel_feed_mm_per_min, Role::Channel);
            m_out.paths.back().end = m_out.moves.size();
            m_out.channels.push_back(
                {c.id, start, apex, end, ch.a1, ch.a2, m_channel_height[ch.crossing]});
        }
    }
};

} // namespace

std::vector<FeatureReach>
feature_reach(const StrandGraph& graph, const presets::PresetSet& presets,
              const std::vector<std::optional<presets::ChannelSide>>& pattern_sides) {
    design::Design d; // the planner's zones need no design beyond these
    d.presets = presets;
    d.patterns.resize(pattern_sides.size());
    for (std::size_t i = 0; i < pattern_sides.size(); ++i)
        d.patterns[i].channel_long_side = pattern_sides[i];
    Planner p(d, graph, presets);
    return p.reach();
}

std::string channel_summary(const Toolpath& tp, const presets::Process& pc) {
    if (tp.channels.empty())
        return "";
    double h_lo = 1e300, h_hi = 0, a_lo = 1e300, a_hi = 0;
    std::size_t taller = 0, longer = 0;
    for (const ChannelGeometry& ch : tp.channels) {
        const double a = std::min(ch.first_half_mm, ch.second_half_mm);
        h_lo = std::min(h_lo, ch.height_mm);
        h_hi = std::max(h_hi, ch.height_mm);
        a_lo = std::min(a_lo, a);
        a_hi = std::max(a_hi, a);
        taller += ch.height_mm > pc.channel_height_mm + EPS;
        longer += a > pc.channel_half_base_mm + EPS;
    }
    auto span = [](double lo, double hi) {
        return hi - lo < 5e-4 ? mm(lo) : format_fixed(lo, 2) + "-" + mm(hi);
    };
    const std::string n = std::to_string(tp.channels.size());
    return "channels: clear height " + span(h_lo, h_hi) + " (" +
           (taller ? "grown from " + mm(pc.channel_height_mm) + " to clear the slider at " +
                         std::to_string(taller) + " of " + n
                   : "the process's " + mm(pc.channel_height_mm) + " everywhere") +
           "), first half " + span(a_lo, a_hi) + " (" +
           (longer ? "grown from " + mm(pc.channel_half_base_mm) + " at " + std::to_string(longer) +
                         " of " + n +
                         (pc.channel_clear_nozzle_body ? ", for the slider's clearance or the "
                                                         "nozzle's body"
                                                       : ", for the slider's clearance")
                   : "the process's " + mm(pc.channel_half_base_mm) + " everywhere") +
           ")";
}

Toolpath plan_toolpath(const design::Design& design, const StrandGraph& graph,
                       const presets::PresetSet& presets) {
    Planner p(design, graph, presets);
    Toolpath tp = p.plan();
    // Every move, travel included, within the printer's height (a printer preset may be as
    // low as a user's profile says).
    const presets::Printer& pr = presets.printer;
    const double top = std::min(pr.max_height_mm, pr.limit_z.max);
    double highest = 0;
    for (const Move& m : tp.moves)
        if (m.kind == Move::Kind::Linear)
            highest = std::max(highest, m.to.z);
    if (highest > top + 1e-9)
        throw InputError(design.file, "",
                         "the print needs the nozzle at Z " + format_fixed(highest, 2) +
                             " mm (lifts, channels and travel above them), above what " + pr.name +
                             " reaches (" + format_fixed(top, 2) +
                             " mm: max_height_mm / travel limits)");
    return tp;
}

} // namespace pdw::gcode

// Property tests over the G-code of every example, read back from the text pdwcam wrote.
#include "gcode/compile.hpp"
#include "job/job.hpp"
#include "support/gcode_model.hpp"

#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>
#include <map>

using namespace pdw;
using namespace pdw::gcode;
using pdw::test::ParsedMove;

namespace {

constexpr double COORD_EPS = 1.5e-3; // coordinates are written with 3 decimals

struct Compiled {
    CompileResult result;
    test::ParsedGcode g;
};

const Compiled& compiled(const std::string& path) {
    static std::map<std::string, Compiled> cache;
    auto it = cache.find(path);
    if (it == cache.end()) {
        Compiled c;
        c.result = job::compile(design::load_design(path));
        c.g = test::parse_gcode(c.result.gcode.text);
        it = cache.emplace(path, std::move(c)).first;
    }
    return it->second;
}

bool extrudes(const ParsedMove& m) {
    return m.e > 0 && (std::abs(m.x - m.x0) + std::abs(m.y - m.y0) + std::abs(m.z - m.z0)) > 0;
}

double seg_dist(double px, double py, double ax, double ay, double bx, double by, double* t_out) {
    double dx = bx - ax, dy = by - ay, L2 = dx * dx + dy * dy;
    double t = L2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / L2, 0.0, 1.0) : 0.0;
    if (t_out)
        *t_out = t;
    return std::hypot(px - (ax + t * dx), py - (ay + t * dy));
}

/// A continuous extrusion of one strand role: consecutive extruding moves of "Top strand" or
/// "Bottom strand" with nothing in between.
struct StrandPath {
    std::vector<const ParsedMove*> moves;
    std::string type;
};
std::vector<StrandPath> strand_paths(const std::vector<ParsedMove>& moves) {
    std::vector<StrandPath> paths;
    const ParsedMove* prev = nullptr;
    for (const auto& m : moves) {
        const bool strand = extrudes(m) && (m.type == "Top strand" || m.type == "Bottom strand");
        if (strand && !(prev && prev + 1 == &m && prev->type == m.type))
            paths.push_back({{}, m.type});
        if (strand)
            paths.back().moves.push_back(&m);
        prev = strand ? &m : nullptr;
    }
    return paths;
}

class Example : public ::testing::TestWithParam<std::string> {
  protected:
    const Compiled& c() const { return compiled(GetParam()); }
    const presets::PresetSet& ps() const { return c().result.presets; }
};

std::string name_of(const ::testing::TestParamInfo<std::string>& info) {
    std::string n = std::filesystem::path(info.param).stem().string();
    for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch)))
            ch = '_';
    return n;
}

} // namespace

TEST_P(Example, EveryExtrusionIsOnTheBedOrInThePurgeArea) {
    const presets::Printer& p = ps().printer;
    double hw = ps().process.strand_width_mm / 2;
    for (const auto& m : c().g.moves) {
        if (!extrudes(m))
            continue;
        for (auto [x, y] : {std::pair{m.x0, m.y0}, std::pair{m.x, m.y}}) {
            bool on_bed = x - hw >= p.bed_x.min - COORD_EPS && x + hw <= p.bed_x.max + COORD_EPS &&
                          y - hw >= p.bed_y.min - COORD_EPS && y + hw <= p.bed_y.max + COORD_EPS;
            bool purge = !m.in_body && p.purge_x.contains(x) && p.purge_y.contains(y);
            EXPECT_TRUE(on_bed || purge) << "line " << m.line << " extrudes at " << x << ", " << y;
        }
    }
}

TEST_P(Example, EveryMoveIsInsideTheFirmwareTravelLimits) {
    const presets::Printer& p = ps().printer;
    ASSERT_FALSE(c().g.moves.empty());
    for (const auto& m : c().g.moves) {
        EXPECT_TRUE(p.limit_x.contains(m.x) && p.limit_y.contains(m.y) && p.limit_z.contains(m.z))
            << "line " << m.line << ": " << m.x << ", " << m.y << ", " << m.z;
        EXPECT_LE(m.z, p.max_height_mm);
    }
}

TEST_P(Example, NozzleNeverEntersMaterialDepositedEarlier) {
    // Every extruding or travel move, sampled every 0.1 mm, stays at or above the surface of
    // every earlier deposit under it, anywhere across the bead (not only near its centre
    // line): a stadium w x h on the bed (flat top, round edges of radius h/2), a round bead of
    // diameter w in the air; the nozzle height of a deposit is its top.
    const auto& mv = c().g.moves;
    const double w = ps().process.strand_width_mm, h = ps().process.strand_height_mm;
    auto surface = [&](double top, double r) { // bead surface at offset r from its centre line
        const bool on_bed = top <= h + COORD_EPS;
        if (on_bed) {
            const double flat = 0.5 * (w - h);
            if (r <= flat)
                return top;
            const double e = std::min(r - flat, 0.5 * h);
            return top - 0.5 * h + std::sqrt(0.25 * h * h - e * e);
        }
        const double e = std::min(r, 0.5 * w);
        return top - 0.5 * w + std::sqrt(0.25 * w * w - e * e);
    };
    struct Dep {
        double ax, ay, az, bx, by, bz;
        std::size_t move;
        int path;          // continuous extrusion it belongs to
        double path_s_end; // its arc length along that path at its end
    };
    // The last millimetre of the path being drawn is the bead under the nozzle, not material
    // deposited earlier (a curved ramp lies within a half width of itself).
    constexpr double SELF_MM = 1.0;
    int path = 0;
    double path_s = 0;
    std::vector<Dep> deps;
    std::map<std::pair<int, int>, std::vector<int>> grid;
    const double cell = 2.0;
    auto key = [&](double x, double y) {
        return std::pair<int, int>{static_cast<int>(std::floor(x / cell)),
                                   static_cast<int>(std::floor(y / cell))};
    };
    std::size_t checked = 0;
    for (std::size_t i = 0; i < mv.size(); ++i) {
        const auto& m = mv[i];
        if (!m.in_body)
            continue;
        if (!extrudes(m)) { // a travel or retraction ends the continuous extrusion
            ++path;
            path_s = 0;
        }
        double L = std::hypot(m.x - m.x0, m.y - m.y0);
        int n = std::max(1, static_cast<int>(std::ceil(L / 0.1)));
        for (int k = 0; k <= n; ++k) {
            double t = static_cast<double>(k) / n;
            double px = m.x0 + t * (m.x - m.x0), py = m.y0 + t * (m.y - m.y0),
                   pz = m.z0 + t * (m.z - m.z0);
            auto it = grid.find(key(px, py));
            if (it == grid.end())
                continue;
            for (int di : it->second) {
                const Dep& d = deps[di];
                if (d.path == path && d.path_s_end > path_s - SELF_MM)
                    continue; // the strand being drawn
                double u;
                const double r = seg_dist(px, py, d.ax, d.ay, d.bx, d.by, &u);
                if (r > 0.5 * w - 0.01)
                    continue;
                const double top = surface(d.az + u * (d.bz - d.az), r);
                ++checked;
                ASSERT_GE(pz, top - COORD_EPS)
                    << "line " << m.line << " (" << m.type << ") at " << px << ", " << py
                    << " is at z " << pz << " below a deposit whose top is at " << top << " (line "
                    << mv[d.move].line << ", " << mv[d.move].type << ", " << r
                    << " mm off its centre line)";
            }
        }
        if (extrudes(m) && L > 0) {
            path_s += m.length_xyz();
            deps.push_back({m.x0, m.y0, m.z0, m.x, m.y, m.z, i, path, path_s});
            int idx = static_cast<int>(deps.size()) - 1;
            auto [i0, j0] = key(std::min(m.x0, m.x) - w, std::min(m.y0, m.y) - w);
            auto [i1, j1] = key(std::max(m.x0, m.x) + w, std::max(m.y0, m.y) + w);
            for (int a = i0; a <= i1; ++a)
                for (int b = j0; b <= j1; ++b)
                    grid[{a, b}].push_back(idx);
        }
    }
    if (!c().result.graph.crossings.empty()) {
        EXPECT_GT(checked, 0u);
    }
}

TEST_P(Example, LiftedStrandsClearTheBottomStrandAtSlidingCrossings) {
    // Every sliding crossing of the strand graph, not the planner's list of lifts (a crossing
    // the planner forgot would never be examined), placed on the bed by the documented rule:
    // the bounding box's centre at placement.center_mm (default the bed's centre), rotated by
    // placement.rotation_deg about it.
    const presets::Process& pr = ps().process;
    const presets::Printer& printer = ps().printer;
    const design::Design d = design::load_design(GetParam());
    const design::StrandGraph& graph = c().result.graph;
    const Box2 b = graph.bounds();
    const Vec2 centre{(b.x_min + b.x_max) / 2, (b.y_min + b.y_max) / 2};
    const Vec2 target = d.placement.center_mm.value_or(Vec2{
        (printer.bed_x.min + printer.bed_x.max) / 2, (printer.bed_y.min + printer.bed_y.max) / 2});
    const double rot = d.placement.rotation_deg * PI / 180;
    // A bottom strand's top is the nozzle height on the bed: h less the first-layer squish.
    const double bed_top = pr.strand_height_mm - pr.first_layer_squish_mm;
    const double need = bed_top + pr.lift_gap_mm + pr.strand_height_mm;
    std::size_t sliding = 0;
    for (const auto& x : graph.crossings) {
        if (x.type != design::ConnectionType::Sliding)
            continue;
        ++sliding;
        const Vec2 at = target + rotated(x.pos - centre, rot);
        int passes = 0;
        for (const auto& m : c().g.moves) {
            if (!extrudes(m) || m.type != "Top strand")
                continue;
            double t;
            if (seg_dist(at.x, at.y, m.x0, m.y0, m.x, m.y, &t) > 2 * COORD_EPS)
                continue;
            double z = m.z0 + t * (m.z - m.z0);
            EXPECT_GE(z, need - COORD_EPS) << "crossing " << x.id << " line " << m.line;
            ++passes;
        }
        EXPECT_GE(passes, 1) << "no lifted strand over sliding crossing " << x.id << " at " << at.x
                             << ", " << at.y;
        // The plateau: within the documented hold of the crossing (the half-length where the
        // two beads overlap, 0.5 w (1 + cos a) / sin a, plus lift_margin_mm) the slider's
        // nozzle stays at the lifted height. Each move's part inside that circle is an
        // interval of its parameter; z is linear along it, so its ends bound it.
        const double th = x.angle_deg * PI / 180;
        const double hold =
            0.5 * pr.strand_width_mm * (1 + std::cos(th)) / std::sin(th) + pr.lift_margin_mm;
        const double r = hold - 2 * COORD_EPS;
        for (const auto& m : c().g.moves) {
            if (!extrudes(m) || m.type != "Top strand")
                continue;
            const double dx = m.x - m.x0, dy = m.y - m.y0, fx = m.x0 - at.x, fy = m.y0 - at.y;
            const double A = dx * dx + dy * dy, B = 2 * (fx * dx + fy * dy),
                         C = fx * fx + fy * fy - r * r;
            const double disc = B * B - 4 * A * C;
            if (A == 0 || disc < 0)
                continue;
            const double t0 = std::max(0.0, (-B - std::sqrt(disc)) / (2 * A));
            const double t1 = std::min(1.0, (-B + std::sqrt(disc)) / (2 * A));
            if (t0 > t1)
                continue;
            for (double t : {t0, t1})
                EXPECT_GE(m.z0 + t * (m.z - m.z0), need - COORD_EPS)
                    << "crossing " << x.id << ": line " << m.line << " leaves the plateau within "
                    << hold << " mm of it";
        }
    }
    EXPECT_EQ(c().result.toolpath.lifts.size(), sliding);
    // Every ramp of a slider (a Top strand move between the bed and the lifted height) is
    // lift_ramp_mm long horizontally.
    const double bed_z = bed_top;
    for (const auto& m : c().g.moves) {
        if (extrudes(m) && m.type == "Top strand" &&
            std::abs(std::max(m.z, m.z0) - need) < COORD_EPS &&
            std::abs(std::min(m.z, m.z0) - bed_z) < COORD_EPS) {
            EXPECT_NEAR(std::hypot(m.x - m.x0, m.y - m.y0), pr.lift_ramp_mm, 2 * COORD_EPS)
                << "ramp at line " << m.line;
        }
    }
}

TEST_P(Example, ChannelsHaveTheSpecifiedGeometry) {
    const presets::Process& pr = ps().process;
    const auto& mv = c().g.moves;
    // Each channel: consecutive Channel extrusions, a straight rising leg, the rounded apex
    // turn, a straight falling leg.
    std::vector<std::vector<const ParsedMove*>> paths;
    for (std::size_t i = 0; i < mv.size(); ++i) {
        if (!(extrudes(mv[i]) && mv[i].type == "Channel"))
            continue;
        if (paths.empty() || i == 0 || paths.back().back() != &mv[i - 1])
            paths.emplace_back();
        paths.back().push_back(&mv[i]);
    }
    ASSERT_EQ(paths.size(), c().result.toolpath.channels.size());
    std::vector<std::pair<double, double>> sliding;
    for (const auto& l : c().result.toolpath.lifts)
        sliding.push_back({l.at.x, l.at.y});
    const double v = pr.channel_feed_mm_per_min / 60.0, jerk = ps().printer.jerk_mm_per_s.z;
    for (const auto& path : paths) {
        ASSERT_GE(path.size(), 2u);
        const ParsedMove& rise = *path.front();
        const ParsedMove& fall = *path.back();
        // The sharp apex the legs aim at: where the two legs' lines meet (least squares over
        // a rise + (r1 - r0) l = fall_end + (f0 - f1) m; coordinates carry 3 decimals).
        const double ux = rise.x - rise.x0, uy = rise.y - rise.y0, uz = rise.z - rise.z0;
        const double wx = fall.x0 - fall.x, wy = fall.y0 - fall.y, wz = fall.z0 - fall.z;
        const double dx = fall.x - rise.x0, dy = fall.y - rise.y0, dz = fall.z - rise.z0;
        const double a = ux * ux + uy * uy + uz * uz, b = -(ux * wx + uy * wy + uz * wz),
                     cc = wx * wx + wy * wy + wz * wz;
        const double r1 = ux * dx + uy * dy + uz * dz, r2 = -(wx * dx + wy * dy + wz * dz);
        const double det = a * cc - b * b;
        ASSERT_GT(det, 0) << "parallel legs at line " << rise.line;
        const double lam = (r1 * cc - b * r2) / det, mu = (a * r2 - b * r1) / det;
        const double axp = rise.x0 + lam * ux, ayp = rise.y0 + lam * uy, azp = rise.z0 + lam * uz;
        EXPECT_NEAR(std::hypot(axp - (fall.x + mu * wx), ayp - (fall.y + mu * wy)), 0,
                    2 * COORD_EPS)
            << "the legs of the channel at line " << rise.line << " do not meet";
        EXPECT_GE(lam, 1.0 - 1e-9) << "line " << rise.line;
        ParsedMove up = rise, down = fall;
        up.x = down.x0 = axp;
        up.y = down.y0 = ayp;
        up.z = down.z0 = azp;
        // The turn: never above the sharp apex, never below its own ends, and with
        // channel_apex_speed_fraction f the Z velocity changes at each junction by at most the
        // printer's Z jerk / f (the firmware keeps f of the feed); a sharp apex without it.
        const double lo = std::min(rise.z, fall.z0);
        for (std::size_t k = 1; k + 1 < path.size(); ++k) {
            EXPECT_LE(path[k]->z, azp + COORD_EPS) << "line " << path[k]->line;
            EXPECT_GE(path[k]->z, lo - COORD_EPS) << "line " << path[k]->line;
        }
        const double fraction = pr.channel_apex_speed_fraction;
        if (fraction > 0) {
            EXPECT_GT(path.size(), 2u) << "line " << rise.line;
            for (std::size_t k = 0; k + 1 < path.size(); ++k) {
                auto vz = [&](const ParsedMove& m) { return v * (m.z - m.z0) / m.length_xyz(); };
                EXPECT_LE(std::abs(vz(*path[k + 1]) - vz(*path[k])), jerk / fraction + 1e-3)
                    << "junction at line " << path[k]->line;
            }
        } else {
            EXPECT_EQ(path.size(), 2u) << "line " << rise.line;
            EXPECT_NEAR(lam, 1.0, 1e-9); // a sharp apex
        }
        // Height: the apex stands channel_height (2 x width) plus the channel strand above the
        // bottom strand's top (the nozzle height on the bed: h less the first-layer squish);
        // both feet land on the bottom strand.
        const double bed_top = pr.strand_height_mm - pr.first_layer_squish_mm;
        EXPECT_NEAR(up.z0, bed_top, COORD_EPS);
        EXPECT_NEAR(down.z, bed_top, COORD_EPS);
        // The clear height is the paper's 2 w where that clears the slider, grown (never past
        // channel_max_height_mm) where it does not.
        const double H = up.z - bed_top - pr.strand_height_mm;
        EXPECT_GE(H, pr.channel_height_mm - COORD_EPS) << "line " << up.line;
        EXPECT_LE(H, pr.channel_max_height_mm + COORD_EPS) << "line " << up.line;
        // The underside of both legs clears the slider's top by channel_clearance_mm over the
        // whole stretch where the slider overlaps the channel (independently of the planner:
        // the slider's height and direction are read from the G-code).
        {
            const double w = pr.strand_width_mm, h = pr.strand_height_mm;
            double top_z = -1, tx = 0, ty = 0;
            for (const auto& m : mv) {
                double t;
                if (!extrudes(m) || m.type != "Top strand" ||
                    seg_dist(up.x, up.y, m.x0, m.y0, m.x, m.y, &t) > 1e-3)
                    continue;
                top_z = m.z0 + t * (m.z - m.z0);
                tx = m.x - m.x0;
                ty = m.y - m.y0;
            }
            ASSERT_GT(top_z, 0) << "no slider over the channel at line " << up.line;
            const double lx = up.x - up.x0, ly = up.y - up.y0;
            const double cos_t =
                std::abs(tx * lx + ty * ly) / (std::hypot(tx, ty) * std::hypot(lx, ly));
            const double sin_t = std::sqrt(std::max(0.0, 1 - cos_t * cos_t));
            const double over = 0.5 * w * (1 + cos_t) / sin_t;
            // The turn lies within the overlap (along each leg, at that leg's angle to the
            // slider), where the straight legs stand higher than at its edges: the clearance
            // found there holds for it.
            auto overlap_along = [&](const ParsedMove& leg) {
                const double gx = leg.x - leg.x0, gy = leg.y - leg.y0;
                const double cg =
                    std::abs(tx * gx + ty * gy) / (std::hypot(tx, ty) * std::hypot(gx, gy));
                return 0.5 * w * (1 + cg) / std::sqrt(std::max(0.0, 1 - cg * cg));
            };
            EXPECT_LE(std::hypot(rise.x - axp, rise.y - ayp), overlap_along(up) + COORD_EPS)
                << "line " << rise.line;
            EXPECT_LE(std::hypot(fall.x0 - axp, fall.y0 - ayp), overlap_along(down) + COORD_EPS)
                << "line " << fall.line;
            for (const ParsedMove* leg : {&up, &down}) {
                const double len = std::hypot(leg->x - leg->x0, leg->y - leg->y0);
                const double apex_z = std::max(leg->z0, leg->z), foot_z = std::min(leg->z0, leg->z);
                // Lowest underside over the overlap: at distance `over` from the apex.
                const double z_noz = apex_z - (apex_z - foot_z) * std::min(1.0, over / len);
                EXPECT_GE(z_noz - h - top_z, pr.channel_clearance_mm - COORD_EPS)
                    << "channel at line " << up.line << " over a slider at z " << top_z;
            }
        }
        // Centred: the apex is over a sliding crossing.
        double best = 1e9;
        for (auto [x, y] : sliding)
            best = std::min(best, std::hypot(up.x - x, up.y - y));
        EXPECT_LT(best, COORD_EPS) << "channel apex at line " << up.line;
        // Second half 20 % longer than the first, the first at least the configured half base.
        double first = std::hypot(up.x - up.x0, up.y - up.y0);
        double second = std::hypot(down.x - down.x0, down.y - down.y0);
        EXPECT_GE(first, pr.channel_half_base_mm - COORD_EPS);
        EXPECT_NEAR(second / first, 1 + pr.channel_extension, 3e-3) << "line " << up.line;
    }
}

TEST_P(Example, FeedRatesFollowTheRole) {
    const presets::Process& pr = ps().process;
    for (const auto& m : c().g.moves) {
        if (!m.in_body)
            continue;
        if (extrudes(m)) {
            double want =
                m.type == "Channel" ? pr.channel_feed_mm_per_min : pr.strand_feed_mm_per_min;
            EXPECT_DOUBLE_EQ(m.f, want) << "line " << m.line << " (" << m.type << ")";
        } else if (m.e == 0 && (m.x != m.x0 || m.y != m.y0)) {
            EXPECT_DOUBLE_EQ(m.f, pr.travel_feed_mm_per_min) << "travel at line " << m.line;
        }
    }
}

TEST_P(Example, ExtrusionPerMillimetreIsTheCrossSectionFormula) {
    const presets::Process& pr = ps().process;
    double af = PI * ps().printer.filament_diameter_mm * ps().printer.filament_diameter_mm / 4;
    double w = pr.strand_width_mm, h = pr.strand_height_mm;
    double bed = ((std::max(w, h) - std::min(w, h)) * std::min(w, h) +
                  PI * std::min(w, h) * std::min(w, h) / 4) /
                 af;
    double air = PI * w * w / 4 / af;
    for (const auto& m : c().g.moves) {
        if (!m.in_body || !extrudes(m))
            continue;
        bool in_air = std::max(m.z0, m.z) > h - pr.first_layer_squish_mm + 1e-6;
        double k = in_air ? air : bed;
        double L = m.length_xyz();
        // Tolerance: E is written with 5 decimals, coordinates with 3 (length error <= 2e-3).
        EXPECT_NEAR(m.e, k * L, 1e-5 + k * 2e-3 + 1e-4 * k * L) << "line " << m.line;
    }
}

TEST_P(Example, OpenStrandsLieOnTheBedForTheAnchorAtBothEnds) {
    // Every printed path of an open strand (designs without closed strands: no joints) runs
    // anchor_mm on the bed from each end before it climbs, and no channel foot stands within
    // anchor_mm of a strand's end.
    for (const auto& st : c().result.graph.strands)
        if (st.closed)
            GTEST_SKIP() << "closed strands are printed in pieces joined mid-strand";
    const presets::Process& pr = ps().process;
    const double bed_z = pr.strand_height_mm - pr.first_layer_squish_mm, anchor = pr.anchor_mm;
    const std::vector<StrandPath> paths = strand_paths(c().g.moves);
    std::vector<std::pair<double, double>> ends;
    for (const StrandPath& p : paths) {
        ends.push_back({p.moves.front()->x0, p.moves.front()->y0});
        ends.push_back({p.moves.back()->x, p.moves.back()->y});
        // Walk in from each end to the first point above the bed.
        for (int dir : {+1, -1}) {
            double run = 0;
            const int n = static_cast<int>(p.moves.size());
            for (int k = dir > 0 ? 0 : n - 1; k >= 0 && k < n; k += dir) {
                const ParsedMove& m = *p.moves[static_cast<std::size_t>(k)];
                if (std::max(m.z0, m.z) > bed_z + COORD_EPS)
                    break;
                run += std::hypot(m.x - m.x0, m.y - m.y0);
            }
            double total = 0;
            for (const ParsedMove* m : p.moves)
                total += std::hypot(m->x - m->x0, m->y - m->y0);
            if (run < total - COORD_EPS) { // it climbs somewhere
                EXPECT_GE(run, anchor - 2 * COORD_EPS)
                    << "path at line " << p.moves.front()->line << " climbs after " << run
                    << " mm from its " << (dir > 0 ? "start" : "end");
            }
        }
    }
    for (const auto& m : c().g.moves)
        if (extrudes(m) && m.type == "Channel")
            for (auto [x, y] : ends)
                for (auto [fx, fy] : {std::pair{m.x0, m.y0}, std::pair{m.x, m.y}})
                    if (std::abs(std::min(m.z0, m.z) - bed_z) < COORD_EPS &&
                        (fx == m.x0 ? m.z0 : m.z) < bed_z + COORD_EPS) {
                        EXPECT_GE(std::hypot(fx - x, fy - y), anchor - 2 * COORD_EPS)
                            << "channel foot at line " << m.line << " next to a strand end";
                    }
}

TEST_P(Example, CutStrandsAreJoinedWithALap) {
    // Where a strand is printed in pieces (a lifted piece meets a bottom piece), the lifted
    // piece's end lies on the bottom piece, joint_overlap_mm past the bottom piece's end where
    // the free strand around the cut allows, never less than half a strand width: the pieces
    // overlap instead of meeting end to end.
    const presets::Process& pr = ps().process;
    const double w = pr.strand_width_mm;
    const std::vector<StrandPath> paths = strand_paths(c().g.moves);
    auto on_path = [&](const StrandPath& q, double x, double y) {
        double best = 1e9;
        for (const ParsedMove* m : q.moves)
            best = std::min(best, seg_dist(x, y, m->x0, m->y0, m->x, m->y, nullptr));
        return best;
    };
    int joints = 0;
    for (const StrandPath& top : paths) {
        if (top.type != "Top strand")
            continue;
        for (const ParsedMove* e : {top.moves.front(), top.moves.back()}) {
            const double x = e == top.moves.front() ? e->x0 : e->x;
            const double y = e == top.moves.front() ? e->y0 : e->y;
            for (const StrandPath& bottom : paths) {
                if (bottom.type != "Bottom strand")
                    continue;
                for (const ParsedMove* b : {bottom.moves.front(), bottom.moves.back()}) {
                    const double bx = b == bottom.moves.front() ? b->x0 : b->x;
                    const double by = b == bottom.moves.front() ? b->y0 : b->y;
                    const double d = std::hypot(x - bx, y - by);
                    if (d > pr.joint_overlap_mm + w)
                        continue; // not this joint
                    if (on_path(bottom, x, y) > 2 * COORD_EPS)
                        continue; // a bottom strand's end near a lifted strand's end elsewhere
                    ++joints;
                    // Along a straight or gently curved side the chord is the lap's length.
                    EXPECT_GE(d, std::min(pr.joint_overlap_mm, w / 2) - 2 * COORD_EPS)
                        << "the lifted piece ending at line " << e->line << " laps only " << d
                        << " mm over the piece ending at line " << b->line;
                }
            }
        }
    }
    // Squares and circles with sliding crossings have joints; every one is checked above.
    bool cut = false;
    for (const auto& st : c().result.graph.strands)
        cut = cut || st.closed;
    if (cut && !c().result.toolpath.lifts.empty() &&
        c().result.toolpath.runs > static_cast<int>(c().result.graph.strands.size())) {
        EXPECT_GT(joints, 0);
    }
}

TEST_P(Example, PartFanOnlyOverWhatBridges) {
    // The fan (M106 S = percent of 255, M107 off) is at bridge_fan_percent while a strand is in
    // the air (a lifted stretch: either end above the bed-level height) or a channel is drawn,
    // and at fan_percent on the bed (bottom strands, on-bed stretches of lifted strands, fused
    // crossings on the bed).
    const presets::Process& pr = ps().process;
    const auto& lines = c().g.lines;
    std::vector<double> fan_at(lines.size() + 2, 0); // fan duty (0..255) before line n
    double fan = 0;
    for (std::size_t n = 0; n < lines.size(); ++n) {
        fan_at[n + 1] = fan;
        const std::string& l = lines[n];
        if (l.rfind("M107", 0) == 0)
            fan = 0;
        else if (l.rfind("M106", 0) == 0) {
            const auto sp = l.find('S');
            fan = sp == std::string::npos ? 255 : std::atof(l.c_str() + sp + 1);
        }
    }
    auto duty = [](double percent) { return std::round(percent / 100.0 * 255.0); };
    const double bed_z = pr.strand_height_mm - pr.first_layer_squish_mm;
    int checked = 0;
    for (const auto& m : c().g.moves) {
        if (!m.in_body || !extrudes(m) || m.line <= 0)
            continue;
        const bool in_air = std::max(m.z0, m.z) > bed_z + COORD_EPS;
        const double want =
            in_air || m.type == "Channel" ? duty(pr.bridge_fan_percent) : duty(pr.fan_percent);
        EXPECT_DOUBLE_EQ(fan_at[static_cast<std::size_t>(m.line)], want)
            << "line " << m.line << " (" << m.type << (in_air ? ", in the air" : ", on the bed")
            << ")";
        ++checked;
    }
    EXPECT_GT(checked, 0);
}

TEST_P(Example, RetractionsZMovesAndTravelHeightFollowTheProcess) {
    const presets::Process& pr = ps().process;
    double top = -1e9; // the highest nozzle position extruded so far: the top of the print
    int travels = 0;
    for (const auto& m : c().g.moves) {
        if (!m.in_body)
            continue;
        const bool xy = m.x != m.x0 || m.y != m.y0;
        if (m.e != 0 && !xy && m.z == m.z0) { // retract or unretract
            EXPECT_NEAR(std::abs(m.e), pr.retract_length_mm, 1e-5) << "line " << m.line;
            EXPECT_DOUBLE_EQ(m.f, pr.retract_feed_mm_per_min) << "line " << m.line;
        } else if (m.e == 0 && !xy && m.z != m.z0) {
            EXPECT_DOUBLE_EQ(m.f, pr.z_feed_mm_per_min) << "Z move at line " << m.line;
        } else if (m.e == 0 && xy && top > -1e9) {
            ++travels;
            EXPECT_GE(m.z, top + pr.travel_clearance_mm - COORD_EPS)
                << "travel at line " << m.line << " over a print whose top is at " << top;
        } else if (m.e > 0) {
            top = std::max({top, m.z0, m.z});
        }
    }
    if (c().result.graph.strands.size() > 1) {
        EXPECT_GT(travels, 0);
    }
}

TEST_P(Example, RetractionsAreBalanced) {
    double state = 0; // filament pulled back
    int retractions = 0;
    for (const auto& m : c().g.moves) {
        if (!m.in_body)
            continue;
        bool e_only = m.x == m.x0 && m.y == m.y0 && m.z == m.z0 && m.e != 0;
        if (e_only) {
            state += m.e;
            retractions += m.e < 0;
            EXPECT_LE(state, 1e-9) << "line " << m.line << ": unretract without retraction";
            EXPECT_GE(state, -ps().process.retract_length_mm - 1e-9) << "line " << m.line;
        } else if (m.e > 0) {
            EXPECT_NEAR(state, 0, 1e-9) << "line " << m.line << " extrudes while retracted";
        } else if (m.x != m.x0 || m.y != m.y0) {
            EXPECT_LT(state, 0) << "line " << m.line << " travels without retraction";
        }
    }
    EXPECT_GT(retractions, 0);
}

TEST_P(Example, HeatersAreSetAndWaitedForBeforeTheFirstExtrusion) {
    const auto& g = c().g;
    ASSERT_GT(g.first_extrusion_line, 0);
    ASSERT_GT(g.m109_line, 0);
    ASSERT_GT(g.m190_line, 0);
    EXPECT_LT(g.m109_line, g.first_extrusion_line);
    EXPECT_LT(g.m190_line, g.first_extrusion_line);
    EXPECT_GE(g.m109_temp, ps().printer.min_extrusion_temp_c);
    // The process's temperatures where it sets them, else the material's.
    const presets::Process& pr = ps().process;
    EXPECT_DOUBLE_EQ(g.m109_temp,
                     pr.nozzle_temp_c >= 0 ? pr.nozzle_temp_c : ps().material.nozzle_temp_c);
    EXPECT_DOUBLE_EQ(g.m190_temp, pr.bed_temp_c >= 0 ? pr.bed_temp_c : ps().material.bed_temp_c);
    EXPECT_TRUE(g.relative_e);
}

TEST_P(Example, HeaderAndProgressAreComplete) {
    const auto& lines = c().g.lines;
    ASSERT_GT(lines.size(), 20u);
    EXPECT_EQ(lines[0].rfind("; generated by pdwcam " PDWCAM_VERSION, 0), 0u);
    std::string text = c().result.gcode.text;
    EXPECT_NE(text.find("; estimated printing time (normal mode) = "), std::string::npos);
    EXPECT_NE(text.find("; filament used [mm] = "), std::string::npos);
    EXPECT_NE(text.find("; filament used [g] = "), std::string::npos);
    // PrusaSlicer's role names for viewers, ours in the comment after them, bead size tags.
    EXPECT_NE(text.find(";TYPE:External perimeter\n; pdwcam role: Bottom strand\n;WIDTH:"),
              std::string::npos);
    EXPECT_NE(text.find("\n;HEIGHT:"), std::string::npos);
    EXPECT_NE(text.find("\nM201 X"), std::string::npos);
    EXPECT_NE(text.find("\nM204 P"), std::string::npos);
    EXPECT_NE(text.find("\nM205 X"), std::string::npos);
    EXPECT_EQ(text.find("\nM203"), std::string::npos); // the viewer misreads it (mm/min)
    int last = -1;
    for (const auto& l : lines)
        if (l.rfind("M73 P", 0) == 0) {
            int p = std::atoi(l.c_str() + 5);
            EXPECT_GE(p, last);
            last = p;
        }
    EXPECT_EQ(last, 100);
    for (const auto& l : lines) { // no non-finite number in any command (comments aside)
        const std::string code = l.substr(0, l.find(';'));
        EXPECT_EQ(code.find("nan"), std::string::npos) << l;
        EXPECT_EQ(code.find("inf"), std::string::npos) << l;
    }
}

INSTANTIATE_TEST_SUITE_P(AllExamples, Example, ::testing::ValuesIn(test::example_files()), name_of);
// The same properties with every process value that changes geometry, feeds or temperatures
// away from the defaults (tests/designs/process-*.json), so a hard-coded default fails.
INSTANTIATE_TEST_SUITE_P(NonDefaultProcess, Example,
                         ::testing::ValuesIn(test::design_files("tests/designs")), name_of);

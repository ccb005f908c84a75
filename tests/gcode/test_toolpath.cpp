#include "core/error.hpp"
#include "gcode/compile.hpp"
#include "job/job.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace pdw;
using namespace pdw::gcode;

namespace {

CompileResult compile_json(const std::string& body) {
    return job::compile(design::parse_design(R"({"pdwcam": 1, )" + body + "}", "t.json"));
}

std::string error_of(const std::string& body) {
    try {
        compile_json(body);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace

TEST(CrossSection, StadiumOnTheBedRoundInTheAir) {
    EXPECT_NEAR(strand_area_mm2(0.5, 0.5, false), PI * 0.0625, 1e-15);
    EXPECT_NEAR(strand_area_mm2(0.5, 0.2, false), 0.3 * 0.2 + PI * 0.01, 1e-15);
    EXPECT_NEAR(strand_area_mm2(0.5, 0.2, true), PI * 0.0625, 1e-15);
    EXPECT_NEAR(filament_per_mm(PI * 0.0625, 1.75), 0.0625 / (1.75 * 1.75 / 4), 1e-15);
}

TEST(Toolpath, SlidingGridHasOneChannelAndOneLiftPerCrossing) {
    CompileResult r = compile_json(R"("patterns": [{"type": "grid", "rows": 4, "columns": 3,
        "pitch_mm": 4, "connections": {"default": "sliding", "slider": "vertical"}}])");
    ASSERT_EQ(r.toolpath.channels.size(), 12u);
    ASSERT_EQ(r.toolpath.lifts.size(), 12u);
    // The feet keep the nozzle's body (MK3S: 1 mm tip, 37 degree cone) off the slider, whose
    // round bead's centre lies dz = gap + h - w/2 above the tip landing on a foot: its
    // distance from the cone's surface, (p - r_tip - dz tan a) cos a, must be w/2 + 0.05 mm,
    // so the first half is p at 90 degrees (over the paper's 1.2 mm).
    const double alpha = 37 * PI / 180, dz = 0.3 + 0.5 - 0.25;
    const double a = 0.5 + dz * std::tan(alpha) + (0.25 + 0.05) / std::cos(alpha);
    ASSERT_GT(a, 1.2);
    // At 90 degrees the slider overlaps the channel over s = w/2 either side. The paper's 1.0 mm
    // clear height leaves the default 0.15 mm under a slider lifted 0.3 mm only with a longer
    // base, so the height grows instead: H = (a (gap + h + clearance) + h s) / (a - s).
    const double s = 0.25, H = (a * (0.3 + 0.5 + 0.15) + 0.5 * s) / (a - s);
    for (const auto& ch : r.toolpath.channels) {
        EXPECT_NEAR(ch.first_half_mm, a, 1e-9);
        EXPECT_NEAR(ch.second_half_mm, 1.2 * a, 1e-9);
        EXPECT_NEAR(ch.height_mm, H, 1e-9);
        EXPECT_NEAR(ch.apex.z - 0.5, H + 0.5, 1e-9); // clear height + the channel strand
    }
    for (const auto& l : r.toolpath.lifts)
        EXPECT_NEAR(l.nozzle_z_mm, 0.5 + 0.3 + 0.5, 1e-12);
    // Rows (bottom) printed whole before columns (lifted); every strand in one run.
    EXPECT_EQ(r.toolpath.runs, 7);
}

TEST(Toolpath, DesignIsCentredOnTheBedByDefaultAndPlacementMovesIt) {
    CompileResult r = compile_json(
        R"("patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 10, "overhang_mm": 5}])");
    const Box2& b = r.toolpath.extrusion_bounds;
    EXPECT_NEAR((b.x_min + b.x_max) / 2, 125, 1e-9);
    EXPECT_NEAR((b.y_min + b.y_max) / 2, 105, 1e-9);
    r = compile_json(
        R"("placement": {"center_mm": [40, 30]}, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 10, "overhang_mm": 5}])");
    EXPECT_NEAR((r.toolpath.extrusion_bounds.x_min + r.toolpath.extrusion_bounds.x_max) / 2, 40,
                1e-9);
}

TEST(Toolpath, PrintsTallerThanThePrinterReachesAreRejected) {
    // A sliding grid lifts and travels above 2 mm; a 2 mm printer (a user's profile) cannot.
    const std::string grid =
        R"("patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 10, "overhang_mm": 5, "connections": {"default": "sliding", "slider": "vertical"}}])";
    std::string e = error_of(
        R"("printer": {"inherits": "prusa-mk3s", "name": "low", "max_height_mm": 2}, )" + grid);
    EXPECT_NE(e.find("above what low reaches (2 mm"), std::string::npos) << e;
    EXPECT_EQ(error_of(grid), "(no error)");
}

TEST(Toolpath, DesignsLargerThanTheBedAreRejected) {
    std::string e =
        error_of(R"("patterns": [{"type": "grid", "rows": 2, "columns": 70, "pitch_mm": 4}])");
    EXPECT_NE(e.find("does not fit on the bed of prusa-mk3s"), std::string::npos) << e;
    e = error_of(
        R"("placement": {"center_mm": [3, 100]}, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4}])");
    EXPECT_NE(e.find("does not fit"), std::string::npos) << e;
}

// The bed check includes half the strand's width on every side: strands whose centrelines stop
// w / 4 inside an edge of the bed overhang it by w / 4 and are rejected; 3 w / 4 inside, they
// fit. Each edge on its own (the design moved there by "placement").
TEST(Toolpath, TheBedCheckIncludesHalfTheStrandWidthOnEverySide) {
    const std::string grid =
        R"("patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 10, "overhang_mm": 5}])";
    const CompileResult r = compile_json(grid);
    const Box2 b = r.graph.bounds();
    const double hx = (b.x_max - b.x_min) / 2, hy = (b.y_max - b.y_min) / 2;
    const double w = r.presets.process.strand_width_mm;
    const presets::Range bx = r.presets.printer.bed_x, by = r.presets.printer.bed_y;
    const double cx = (bx.min + bx.max) / 2, cy = (by.min + by.max) / 2;
    for (double inside : {0.25 * w, 0.75 * w})
        for (const auto& [x, y] :
             {std::pair{bx.min + hx + inside, cy}, std::pair{bx.max - hx - inside, cy},
              std::pair{cx, by.min + hy + inside}, std::pair{cx, by.max - hy - inside}}) {
            const std::string e = error_of(R"("placement": {"center_mm": [)" + std::to_string(x) +
                                           ", " + std::to_string(y) + "]}, " + grid);
            if (inside > w / 2)
                EXPECT_EQ(e, "(no error)") << "centre " << x << ", " << y;
            else
                EXPECT_NE(e.find("does not fit on the bed"), std::string::npos)
                    << "centre " << x << ", " << y << ": " << e;
        }
}

// A slider that ends closer to its crossing than the channel's search window along it reaches
// (short anchors, 2 mm of overhang): the feet's clearance from the slider is measured up to its
// end, and every crossing still gets its channel and lift, with G-code that passes the lint.
TEST(Toolpath, SlidersEndingNearTheirCrossingsGetTheirChannels) {
    const CompileResult r = compile_json(
        R"("process": {"inherits": "pdw-paper", "name": "short anchors", "anchor_mm": 0.2},
        "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 5, "overhang_mm": 2,
        "connections": {"default": "sliding", "slider": "vertical"}}])");
    EXPECT_EQ(r.toolpath.channels.size(), 9u);
    EXPECT_EQ(r.toolpath.lifts.size(), 9u);
    EXPECT_EQ(r.gcode.lint.errors, 0u);
}

// The mesh bed levelling area (M555 X Y W H on the MK4 and CORE One, as Prusa's profiles
// compute it) starts at the print's left edge (bead included) or 32 mm from the bed's right
// edge, is at least 32 mm wide, reaches 4 mm in front of the print and ends at its back edge.
// The XL's print area (M555 too) is the print's extent with the bead.
TEST(Toolpath, MeshBedLevellingAreaIsThePrintsAsPrusaComputesIt) {
    auto m555 = [](const std::string& gcode) {
        std::array<double, 4> v{NAN, NAN, NAN, NAN};
        const auto at = gcode.find("\nM555 ");
        if (at == std::string::npos)
            return v;
        std::istringstream line(gcode.substr(at + 6, gcode.find('\n', at + 1) - at - 6));
        std::string word;
        while (line >> word && word[0] != ';')
            for (int k = 0; k < 4; ++k)
                if (word[0] == "XYWH"[k])
                    v[k] = std::stod(word.substr(1));
        return v;
    };
    const std::string small =
        R"("patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 10, "overhang_mm": 5}])";
    const std::string wide =
        R"("patterns": [{"type": "grid", "rows": 2, "columns": 5, "pitch_mm": 10, "overhang_mm": 5}])";
    for (const std::string printer : {"prusa-mk4", "prusa-coreone", "prusa-xl"})
        for (const std::string placement : {"", "right", "wide"}) {
            const bool xl = printer == "prusa-xl";
            std::string body = "\"printer\": \"" + printer + "\", ";
            if (placement == "right") { // the print's right edge 2 mm from the bed's
                const CompileResult centred = compile_json(body + small);
                const Box2 e = centred.toolpath.extrusion_bounds;
                const double x = centred.presets.printer.bed_x.max - 2 - (e.x_max - e.x_min) / 2;
                body += R"("placement": {"center_mm": [)" + std::to_string(x) + ", 100]}, ";
            }
            const CompileResult r = compile_json(body + (placement == "wide" ? wide : small));
            const std::string what = printer + " " + placement;
            const presets::Range bx = r.presets.printer.bed_x;
            const double half = r.presets.process.strand_width_mm / 2;
            const Box2 e = r.toolpath.extrusion_bounds;
            const double x0 = e.x_min - half, x1 = e.x_max + half, y0 = e.y_min - half,
                         y1 = e.y_max + half;
            const auto [x, y, w, h] = m555(r.gcode.text);
            constexpr double TOL = 1.5e-3; // three decimals
            if (xl) {
                EXPECT_NEAR(x, x0, TOL) << what;
                EXPECT_NEAR(y, y0, TOL) << what;
                EXPECT_NEAR(w, x1 - x0, TOL) << what;
                EXPECT_NEAR(h, y1 - y0, TOL) << what;
                continue;
            }
            ASSERT_EQ(placement == "wide", x1 - x0 > 32) << what;
            EXPECT_NEAR(x, placement == "right" ? bx.max - 32 : x0, TOL) << what;
            EXPECT_NEAR(w, placement == "wide" ? x1 - x0 : 32, TOL) << what;
            EXPECT_NEAR(y, y0 - 4, TOL) << what;
            EXPECT_NEAR(h, y1 - y0 + 4, TOL) << what;
        }
}

// The end of a job lifts the nozzle 2 mm above the print's top before parking it higher (the
// MK4's end G-code: "move print head up" twice), both within the printer's height.
TEST(Toolpath, TheEndLiftsClearOfThePrintThenParks) {
    const CompileResult r = compile_json(
        R"("printer": "prusa-mk4", "patterns": [{"type": "grid", "rows": 2, "columns": 2,
        "pitch_mm": 10, "overhang_mm": 5, "connections": {"default": "sliding"}}])");
    const std::string& g = r.gcode.text;
    std::vector<double> ups;
    for (std::size_t at = g.find("; move print head up"); at != std::string::npos;
         at = g.find("; move print head up", at + 1)) {
        const std::size_t start = g.rfind('\n', at) + 1;
        ASSERT_EQ(g.compare(start, 4, "G1 Z"), 0) << g.substr(start, at - start);
        ups.push_back(std::stod(g.substr(start + 4)));
    }
    ASSERT_EQ(ups.size(), 2u);
    const presets::Printer& pr = r.presets.printer;
    EXPECT_GT(r.toolpath.max_z_mm, 1.0); // lifted sliders
    constexpr double TOL = 0.05 + 1e-9;  // heights are written to 0.1 mm
    EXPECT_NEAR(ups[0], std::min(pr.max_height_mm, r.toolpath.max_z_mm + 2), TOL);
    EXPECT_NEAR(ups[1], std::min(pr.max_height_mm, r.toolpath.max_z_mm + pr.park_clearance_mm),
                TOL);
    EXPECT_LT(ups[0], ups[1]);
}

TEST(Toolpath, CrossingsTooCloseForChannelsOrRampsAreRejected) {
    std::string e =
        error_of(R"("patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 2,
        "connections": {"default": "sliding"}}])");
    EXPECT_NE(e.find("too close along strand"), std::string::npos) << e;
    EXPECT_NE(e.find("overlap by"), std::string::npos) << e;
    // Without anchors, a fused crossing's ramps (fused_lift_mm) still need strand past it.
    e = error_of(R"("process": {"anchor_mm": 0, "fused_lift_mm": 0.2},
        "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 4, "overhang_mm": 0.5}])");
    EXPECT_NE(e.find("too close to the start of strand"), std::string::npos) << e;
    // What it needs on that side, not both sides together.
    EXPECT_NE(e.find("of strand on that side, the strand has 0.5 mm"), std::string::npos) << e;
}

TEST(Toolpath, StrandsLieOnTheBedForTheAnchorBeforeTheyClimb) {
    // A sliding grid whose strands end 2 mm past the outer crossings: the channel or lift-over
    // there leaves less than anchor_mm (3 mm) of strand on the bed.
    const std::string grid = R"("patterns": [{"type": "grid", "rows": 3, "columns": 3,
        "pitch_mm": 6, "overhang_mm": %s, "connections": {"default": "sliding"}}])";
    auto with = [&](const char* overhang, const char* process) {
        char buf[512];
        std::snprintf(buf, sizeof buf, grid.c_str(), overhang);
        return std::string(process) + buf;
    };
    std::string e = error_of(with("2", ""));
    EXPECT_NE(e.find("lies on the bed for only"), std::string::npos) << e;
    EXPECT_NE(e.find("it needs anchor_mm = 3 mm there"), std::string::npos) << e;
    EXPECT_NE(e.find("further past the crossing (overhang_mm)"), std::string::npos) << e;
    // The advice is enough: the overhang it asks for compiles.
    const auto more = e.find("let it run ");
    ASSERT_NE(more, std::string::npos);
    const double extra = std::atof(e.c_str() + more + 11);
    const std::string fixed = std::to_string(2 + extra + 1e-3);
    EXPECT_NO_THROW(compile_json(with(fixed.c_str(), ""))) << fixed;
    EXPECT_NO_THROW(compile_json(with("2", R"("process": {"anchor_mm": 0.3}, )")));
    // A longer anchor asks for more.
    e = error_of(with(fixed.c_str(), R"("process": {"anchor_mm": 5}, )"));
    EXPECT_NE(e.find("it needs anchor_mm = 5 mm there"), std::string::npos) << e;
}

TEST(Toolpath, TooCloseAdviceOnlySuggestsWhatHelps) {
    // Two fused crossings with ramps (fused_lift_mm) too close: making one fused does not help,
    // dropping the fused lift does.
    std::string e = error_of(R"("process": {"fused_lift_mm": 0.2, "lift_ramp_mm": 3},
        "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 2, "overhang_mm": 8}])");
    EXPECT_NE(e.find("too close along strand"), std::string::npos) << e;
    EXPECT_EQ(e.find("make one of them fused"), std::string::npos) << e;
    EXPECT_NE(e.find("set fused_lift_mm to 0"), std::string::npos) << e;
    // Channels whose base grew for clearance: a taller channel is the fix.
    e = error_of(R"("process": {"channel_max_height_mm": 1.4, "channel_clearance_mm": 0.25},
        "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 3, "overhang_mm": 8,
        "connections": {"default": "sliding"}}])");
    EXPECT_NE(e.find("too close along strand"), std::string::npos) << e;
    EXPECT_NE(e.find("raise channel_max_height_mm"), std::string::npos) << e;
    EXPECT_NE(e.find("make one of them fused"), std::string::npos) << e;
}

TEST(Toolpath, ShallowCrossingsCannotHaveChannels) {
    // Two straight strands crossing at 10 degrees.
    std::string e = error_of(R"("patterns": [
        {"type": "curve", "id": "a", "interpolation": "polyline", "points": [[-20, 0], [20, 0]]},
        {"type": "curve", "id": "b", "interpolation": "polyline", "points": [[-20, -3.527], [20, 3.527]],
         "connections": {"default": "sliding", "slider": "self"}}])");
    EXPECT_NE(e.find("too shallow for a channel"), std::string::npos) << e;
    // Fused, the same crossing is fine.
    EXPECT_NO_THROW(compile_json(R"("patterns": [
        {"type": "curve", "id": "a", "interpolation": "polyline", "points": [[-20, 0], [20, 0]]},
        {"type": "curve", "id": "b", "interpolation": "polyline", "points": [[-20, -3.527], [20, 3.527]]}])"));
}

TEST(Toolpath, PaperCirclesAtTenPercentCannotAllSlide) {
    // 36 degree crossings in 5 mm lenses leave no room for channels that clear the slider.
    std::string e =
        error_of(R"("patterns": [{"type": "circles", "rows": 2, "columns": 2, "radius_mm": 8,
        "overlap": 0.1, "connections": {"default": "sliding", "slider": "first"}}])");
    EXPECT_TRUE(e.find("too close along strand") != std::string::npos ||
                e.find("too shallow for a channel") != std::string::npos)
        << e;
}

// Sliders stay lifted: a column sliding over four rows leaves the bed once and comes down once,
// never between two sliding crossings; a fused crossing in between brings it down there.
TEST(Toolpath, SlidersStayLiftedBetweenSlidingCrossings) {
    auto drops_between_lifts = [](const Toolpath& tp) {
        int drops = 0;
        for (const auto& path : tp.paths) {
            if (path.role != Role::TopStrand)
                continue;
            // Moves of this path: count returns to the bed strictly between the first and last
            // lifted move.
            std::size_t first = path.end, last = path.move;
            for (std::size_t k = path.move; k < path.end; ++k)
                if (tp.moves[k].kind == Move::Kind::Linear && tp.moves[k].to.z > 0.5 + 1e-9) {
                    first = std::min(first, k);
                    last = k;
                }
            for (std::size_t k = first + 1; k < last; ++k)
                if (tp.moves[k].kind == Move::Kind::Linear && tp.moves[k].to.z < 0.5 + 1e-9)
                    ++drops;
        }
        return drops;
    };
    CompileResult all = compile_json(R"("patterns": [{"type": "grid", "rows": 4, "columns": 2,
        "pitch_mm": 4, "connections": {"default": "sliding", "slider": "vertical"}}])");
    EXPECT_EQ(drops_between_lifts(all.toolpath), 0);
    CompileResult mixed = compile_json(R"("patterns": [{"type": "grid", "id": "g", "rows": 4,
        "columns": 1, "pitch_mm": 6, "connections": {"default": "sliding", "slider": "vertical"}}],
        "overrides": [{"crossing": 2, "type": "fused"}])");
    EXPECT_GE(drops_between_lifts(mixed.toolpath), 1);
    // A span limit brings a slider down between crossings farther apart than it.
    CompileResult limited = compile_json(R"("process": {"max_lifted_span_mm": 2},
        "patterns": [{"type": "grid", "rows": 4, "columns": 2, "pitch_mm": 4,
        "connections": {"default": "sliding", "slider": "vertical"}}])");
    EXPECT_GE(drops_between_lifts(limited.toolpath), 2);
}

// Non-default process values reach the geometry (a hard-coded 20 % extension or gap fails here).
TEST(Toolpath, ChannelExtensionAndLiftGapFollowTheProcess) {
    CompileResult r = compile_json(R"("process": {"channel_extension": 0.5, "lift_gap_mm": 0.4,
        "channel_half_base_mm": 1.5},
        "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 6, "overhang_mm": 6,
        "connections": {"default": "sliding", "slider": "vertical"}}])");
    ASSERT_FALSE(r.toolpath.channels.empty());
    for (const auto& ch : r.toolpath.channels) {
        EXPECT_NEAR(ch.first_half_mm, 1.5, 1e-12);
        EXPECT_NEAR(ch.second_half_mm, 1.5 * 1.5, 1e-12);
    }
    for (const auto& l : r.toolpath.lifts)
        EXPECT_NEAR(l.nozzle_z_mm, 0.5 + 0.4 + 0.5, 1e-12);
}

TEST(Toolpath, MixedStrandsAreSplitIntoRunsAtJoints) {
    // Squares Type 2: each square lies on top at some crossings and below at others.
    CompileResult r = compile_json(R"("patterns": [{"type": "squares", "rows": 2, "columns": 2,
        "side_mm": 12, "overlap": 0.3, "connections": {"default": "sliding", "slider": "horizontal"}}])");
    EXPECT_GT(r.toolpath.runs, 5);
    EXPECT_EQ(r.toolpath.channels.size(), 8u);
}

TEST(Toolpath, FusedLiftRaisesTheLaterStrandOnly) {
    CompileResult r = compile_json(R"("process": {"fused_lift_mm": 0.2},
        "patterns": [{"type": "grid", "rows": 1, "columns": 1, "pitch_mm": 4, "overhang_mm": 5}])");
    EXPECT_NEAR(r.toolpath.max_z_mm, 0.7, 1e-12);
    r = compile_json(
        R"("patterns": [{"type": "grid", "rows": 1, "columns": 1, "pitch_mm": 4, "overhang_mm": 5}])");
    EXPECT_NEAR(r.toolpath.max_z_mm, 0.5, 1e-12);
}

// The channel's long half follows the process's rule: fixed along the bottom strand's own
// direction (rows run +x here: the rows are the bottom strands), against it, or towards the
// more free strand. Read from the channel geometry: the long foot is the one farther from the
// apex.
TEST(Toolpath, ChannelLongSideFollowsTheRule) {
    auto long_side_x = [](const char* rule) {
        CompileResult r = compile_json(std::string(R"("process": {"channel_long_side": ")") + rule +
                                       R"("}, "patterns": [{"type": "grid", "rows": 3,
            "columns": 3, "pitch_mm": 8, "overhang_mm": 8,
            "connections": {"default": "sliding", "slider": "vertical"}}])");
        std::vector<double> signs;
        for (const auto& ch : r.toolpath.channels) {
            const double ds = std::hypot(ch.start.x - ch.apex.x, ch.start.y - ch.apex.y);
            const double de = std::hypot(ch.end.x - ch.apex.x, ch.end.y - ch.apex.y);
            EXPECT_NE(ds, de);
            const Vec3& foot = ds > de ? ch.start : ch.end;
            signs.push_back(foot.x > ch.apex.x ? 1.0 : -1.0);
        }
        return signs;
    };
    for (double s : long_side_x("forward"))
        EXPECT_EQ(s, 1.0);
    for (double s : long_side_x("backward"))
        EXPECT_EQ(s, -1.0);
    // More room: on a row of three crossings the outer channels point outwards (towards the
    // overhang, 8 mm of free strand against the neighbour's zone within 8 mm).
    const auto more = long_side_x("more_room");
    ASSERT_EQ(more.size(), 9u);
    EXPECT_NE(std::count(more.begin(), more.end(), 1.0), 0);
    EXPECT_NE(std::count(more.begin(), more.end(), -1.0), 0);
    EXPECT_NE(error_of(R"("process": {"channel_long_side": "left"}, "patterns": [{"type": "grid",
        "rows": 2, "columns": 2, "pitch_mm": 8}])")
                  .find("channel_long_side"),
              std::string::npos);
}

TEST(Toolpath, SlidersThatComeDownBetweenTheirSlidingCrossingsAreRecorded) {
    // All sliding, columns slide: each column stays lifted over every row, nothing recorded.
    const char* sliding = R"("patterns": [{"type": "grid", "rows": 4, "columns": 3,
        "pitch_mm": 4, "connections": {"default": "sliding", "slider": "vertical"}}])";
    EXPECT_TRUE(compile_json(sliding).toolpath.slider_drops.empty());
    // A fused crossing in the middle of a column: the column comes down to weld there, between
    // its sliding crossings above and below.
    CompileResult r = compile_json(R"("patterns": [{"type": "grid", "rows": 3, "columns": 1,
        "pitch_mm": 4, "connections": {"default": "sliding", "slider": "vertical"}}],
        "overrides": [{"crossing": 2, "type": "fused"}])");
    ASSERT_EQ(r.toolpath.slider_drops.size(), 1u);
    const auto& d = r.toolpath.slider_drops[0];
    EXPECT_NE(d.reason.find("fused crossing"), std::string::npos) << d.reason;
    EXPECT_NE(d.crossing_a, d.crossing_b);
    // Crossings farther apart than max_lifted_span_mm: the slider comes down between each two.
    r = compile_json(R"("process": {"max_lifted_span_mm": 3}, )" + std::string(sliding));
    EXPECT_EQ(r.toolpath.slider_drops.size(), 3u * 3u); // 3 columns, 3 gaps between 4 rows
    for (const auto& x : r.toolpath.slider_drops)
        EXPECT_NE(x.reason.find("farther than max_lifted_span_mm"), std::string::npos) << x.reason;
}

TEST(Toolpath, TheChannelsSizesAreReportedWhereTheyGrew) {
    const char* grid = R"("patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 6,
        "overhang_mm": 8, "connections": {"default": "sliding"}}])";
    CompileResult r = compile_json(grid);
    std::string s = channel_summary(r.toolpath, r.presets.process);
    EXPECT_NE(s.find("grown from 1 mm to clear the slider at 9 of 9"), std::string::npos) << s;
    EXPECT_NE(s.find("first half 1.29 mm (grown from 1.2 mm at 9 of 9"), std::string::npos) << s;
    EXPECT_NE(r.gcode.text.find("\n; " + s + "\n"), std::string::npos); // in the header
    // Where the paper's sizes fit (a taller allowance, no body rule), they are kept and said so.
    r = compile_json(R"("process": {"channel_height_mm": 1.4, "channel_clear_nozzle_body": false},
        )" + std::string(grid));
    s = channel_summary(r.toolpath, r.presets.process);
    EXPECT_NE(s.find("clear height 1.4 mm (the process's 1.4 mm everywhere)"), std::string::npos)
        << s;
    EXPECT_NE(s.find("first half 1.2 mm (the process's 1.2 mm everywhere)"), std::string::npos)
        << s;
    EXPECT_EQ(channel_summary(compile_json(R"("patterns": [{"type": "grid", "rows": 2,
        "columns": 2, "pitch_mm": 6, "overhang_mm": 8}])")
                                  .toolpath,
                              r.presets.process),
              "");
}

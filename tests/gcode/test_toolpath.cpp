#include "core/error.hpp"
#include "gcode/compile.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::gcode;

namespace {

CompileResult compile_json(const std::string& body) {
    return compile_design(design::parse_design(R"({"pdwcam": 1, )" + body + "}", "t.json"));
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
    for (const auto& ch : r.toolpath.channels) {
        EXPECT_NEAR(ch.first_half_mm, 1.2, 1e-12);
        EXPECT_NEAR(ch.second_half_mm, 1.44, 1e-12);
        EXPECT_NEAR(ch.apex.z - 0.5, 1.0 + 0.5, 1e-12); // clear height 2w + the channel strand
    }
    for (const auto& l : r.toolpath.lifts)
        EXPECT_NEAR(l.nozzle_z_mm, 0.5 + 0.1 + 0.5, 1e-12);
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

TEST(Toolpath, DesignsLargerThanTheBedAreRejected) {
    std::string e =
        error_of(R"("patterns": [{"type": "grid", "rows": 2, "columns": 70, "pitch_mm": 4}])");
    EXPECT_NE(e.find("does not fit on the bed of prusa-mk3s"), std::string::npos) << e;
    e = error_of(
        R"("placement": {"center_mm": [3, 100]}, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4}])");
    EXPECT_NE(e.find("does not fit"), std::string::npos) << e;
}

TEST(Toolpath, CrossingsTooCloseForChannelsOrRampsAreRejected) {
    std::string e =
        error_of(R"("patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 2,
        "connections": {"default": "sliding"}}])");
    EXPECT_NE(e.find("too close along strand"), std::string::npos) << e;
    EXPECT_NE(e.find("overlap by"), std::string::npos) << e;
    e = error_of(
        R"("patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 4, "overhang_mm": 0.5,
        "connections": {"default": "sliding"}}])");
    EXPECT_NE(e.find("too close to the end of strand"), std::string::npos) << e;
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
    EXPECT_NE(e.find("too close along strand"), std::string::npos) << e;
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

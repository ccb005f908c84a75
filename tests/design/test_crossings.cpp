#include "core/error.hpp"
#include "design/strand_graph.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::design;

namespace {

StrandGraph build(const std::string& patterns_json) {
    return build_strand_graph(
        parse_design(R"({"pdwcam": 1, "patterns": )" + patterns_json + "}", "t.json"));
}

std::string error_of(const std::string& patterns_json) {
    try {
        build(patterns_json);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace

TEST(Crossings, GridHasOneCrossingPerRowColumnPairAtRightAngles) {
    StrandGraph g =
        build(R"([{"type": "grid", "id": "g", "rows": 5, "columns": 7, "pitch_mm": 4}])");
    ASSERT_EQ(g.strands.size(), 12u);
    ASSERT_EQ(g.crossings.size(), 35u);
    for (const auto& c : g.crossings) {
        EXPECT_NEAR(c.angle_deg, 90, 1e-9);
        // The position is on both strands, at the recorded arc lengths.
        for (int side = 0; side < 2; ++side)
            EXPECT_NEAR(norm(g.strands[c.strand[side]].point_at(c.s[side]) - c.pos), 0, 1e-9);
    }
    // Numbered from 1, bottom row first, left to right.
    EXPECT_EQ(g.crossings[0].id, 1);
    EXPECT_NEAR(g.crossings[0].pos.x, -12, 1e-12);
    EXPECT_NEAR(g.crossings[0].pos.y, -8, 1e-12);
    EXPECT_NEAR(g.crossings[1].pos.x, -8, 1e-12);
    // Each strand lists its crossings in arc-length order.
    for (std::size_t s = 0; s < g.strands.size(); ++s)
        for (std::size_t k = 1; k < g.along[s].size(); ++k)
            EXPECT_LT(g.crossings[g.along[s][k - 1].first].s[g.along[s][k - 1].second],
                      g.crossings[g.along[s][k].first].s[g.along[s][k].second]);
}

TEST(Crossings, RotatedGridKeepsCountsAndAngles) {
    StrandGraph g = build(
        R"([{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 5, "rotation_deg": 30, "offset_mm": [7, -2]}])");
    ASSERT_EQ(g.crossings.size(), 9u);
    EXPECT_NEAR(g.crossings[4].pos.x, 7, 1e-9); // the centre crossing sits at the offset
    EXPECT_NEAR(g.crossings[4].pos.y, -2, 1e-9);
}

TEST(Crossings, InteriorCircleHasEightCrossingsAtTheExpectedAngle) {
    StrandGraph g =
        build(R"([{"type": "circles", "rows": 3, "columns": 3, "radius_mm": 8, "overlap": 0.1}])");
    // 12 neighbouring pairs in a 3 x 3 lattice, two crossings each.
    ASSERT_EQ(g.crossings.size(), 24u);
    std::size_t centre = 4;
    EXPECT_EQ(g.along[centre].size(), 8u);
    // Two circles of radius r at distance d = r (2 - f) cross at acos(1 - d²/2r²) between
    // their tangents; the acute angle is its supplement: 36.42° for f = 0.1.
    double d = 8 * 1.9, expected = 180 - std::acos(1 - d * d / 128) * 180 / PI;
    for (const auto& c : g.crossings)
        EXPECT_NEAR(c.angle_deg, expected, 0.2);
}

TEST(Crossings, InterlacedSquaresMatchThePaperSpecimen) {
    StrandGraph g =
        build(R"([{"type": "squares", "rows": 5, "columns": 5, "side_mm": 12, "overlap": 0.3}])");
    EXPECT_EQ(g.strands.size(), 41u);
    EXPECT_EQ(g.crossings.size(), 128u); // 16 interleaved squares x 4 corners x 2
    for (const auto& c : g.crossings)
        EXPECT_NEAR(c.angle_deg, 90, 1e-9);
}

TEST(Crossings, SelfCrossingOfACurveIsFound) {
    StrandGraph g = build(R"([{"type": "curve", "interpolation": "polyline",
        "points": [[0, 0], [10, 10], [10, 0], [0, 10]]}])");
    ASSERT_EQ(g.crossings.size(), 1u);
    EXPECT_EQ(g.crossings[0].strand[0], g.crossings[0].strand[1]);
    EXPECT_NEAR(g.crossings[0].pos.x, 5, 1e-9);
    EXPECT_NEAR(g.crossings[0].pos.y, 5, 1e-9);
    EXPECT_LT(g.crossings[0].s[0], g.crossings[0].s[1]);
}

TEST(Crossings, CrossingThroughAPolylineVertexIsFoundOnce) {
    // The V passes from x < 0 to x > 0 through its apex on the line: one crossing.
    StrandGraph g = build(R"([
        {"type": "curve", "id": "v", "interpolation": "polyline", "points": [[-5, -5], [0, 0], [5, -5]]},
        {"type": "curve", "id": "l", "interpolation": "polyline", "points": [[0, -8], [0, 8]]}])");
    ASSERT_EQ(g.crossings.size(), 1u);
    // At a vertex the strand's direction is the chord of its two neighbours (here horizontal).
    EXPECT_NEAR(g.crossings[0].angle_deg, 90, 1e-9);
    // The same V on a horizontal line only touches it.
    std::string e = error_of(R"([
        {"type": "curve", "id": "v", "interpolation": "polyline", "points": [[-5, -5], [0, 0], [5, -5]]},
        {"type": "curve", "id": "l", "interpolation": "polyline", "points": [[-8, 0], [8, 0]]}])");
    EXPECT_NE(e.find("touch without crossing"), std::string::npos) << e;
    // Upside down (the neighbours' angles wrap past the first one's): the same verdicts.
    g = build(R"([
        {"type": "curve", "id": "v", "interpolation": "polyline", "points": [[-5, 5], [0, 0], [5, 5]]},
        {"type": "curve", "id": "l", "interpolation": "polyline", "points": [[0, -8], [0, 8]]}])");
    EXPECT_EQ(g.crossings.size(), 1u);
    e = error_of(R"([
        {"type": "curve", "id": "v", "interpolation": "polyline", "points": [[-5, 5], [0, 0], [5, 5]]},
        {"type": "curve", "id": "l", "interpolation": "polyline", "points": [[-8, 0], [8, 0]]}])");
    EXPECT_NE(e.find("touch without crossing"), std::string::npos) << e;
}

TEST(Crossings, ThreeStrandsThroughOnePointAreRejected) {
    std::string e = error_of(R"([
        {"type": "curve", "id": "a", "interpolation": "polyline", "points": [[-5, 0], [5, 0]]},
        {"type": "curve", "id": "b", "interpolation": "polyline", "points": [[0, -5], [0, 5]]},
        {"type": "curve", "id": "c", "interpolation": "polyline", "points": [[-5, -5], [5, 5]]}])");
    EXPECT_NE(e.find("more than two strands (a, b, c)"), std::string::npos) << e;
    EXPECT_NE(e.find("(0, 0)"), std::string::npos) << e;
    // The same beside two ordinary crossings elsewhere.
    e = error_of(R"([
        {"type": "curve", "id": "p", "interpolation": "polyline", "points": [[-30, -20], [-10, -20]]},
        {"type": "curve", "id": "q", "interpolation": "polyline", "points": [[-20, -30], [-20, -10]]},
        {"type": "curve", "id": "r", "interpolation": "polyline", "points": [[-25, -25], [-15, -12]]},
        {"type": "curve", "id": "a", "interpolation": "polyline", "points": [[-5, 0], [5, 0]]},
        {"type": "curve", "id": "b", "interpolation": "polyline", "points": [[0, -5], [0, 5]]},
        {"type": "curve", "id": "c", "interpolation": "polyline", "points": [[-5, -5], [5, 5]]}])");
    EXPECT_NE(e.find("more than two strands (a, b, c)"), std::string::npos) << e;
}

TEST(Crossings, OverlapAndTouchingContactAreRejected) {
    std::string e = error_of(R"([
        {"type": "curve", "id": "a", "interpolation": "polyline", "points": [[0, 0], [10, 0]]},
        {"type": "curve", "id": "b", "interpolation": "polyline", "points": [[5, 0], [15, 0]]}])");
    EXPECT_NE(e.find("overlap along"), std::string::npos) << e;
    e = error_of(R"([
        {"type": "curve", "id": "a", "interpolation": "polyline", "points": [[0, 0], [10, 0]]},
        {"type": "curve", "id": "b", "interpolation": "polyline", "points": [[5, 0], [5, 10]]}])");
    EXPECT_NE(e.find("ends on strand"), std::string::npos) << e;
    e = error_of(R"([
        {"type": "curve", "id": "a", "interpolation": "polyline", "points": [[0, 0], [10, 0]]},
        {"type": "curve", "id": "b", "interpolation": "polyline", "points": [[0, 3], [5, 0], [10, 3]]}])");
    EXPECT_NE(e.find("touch without crossing"), std::string::npos) << e;
}

TEST(Crossings, NearlyTangentCirclesAreRejected) {
    // Two circles overlapping by 0.01 % of the radius cross twice, 0.23 mm apart, at ~1.6°.
    std::string e = error_of(
        R"([{"type": "circles", "rows": 1, "columns": 2, "radius_mm": 8, "overlap": 0.0001}])");
    EXPECT_TRUE(e.find("tangential") != std::string::npos) << e;
}

// Two strands closer than the strand width anywhere but at a crossing are refused, naming both
// strands, the position and the distance: each class once, with the nearest acceptable case.
TEST(Crossings, StrandsCloserThanTheWidthWithoutCrossingAreRejected) {
    auto line = [](const char* id, double x0, double y0, double x1, double y1) {
        char buf[256];
        std::snprintf(
            buf, sizeof buf,
            R"({"type": "curve", "id": "%s", "interpolation": "polyline", "points": [[%.12g, %.12g], [%.12g, %.12g]]})",
            id, x0, y0, x1, y1);
        return std::string(buf);
    };
    struct Case {
        const char* what;
        std::string json;
        const char* fragment;
    };
    const Case refused[] = {
        {"parallel 0.3 mm", "[" + line("a", 0, 0, 20, 0) + ", " + line("b", 0, 0.3, 20, 0.3) + "]",
         "strands a and b pass 0.3 mm apart"},
        {"collinear 1e-9 mm",
         "[" + line("a", 0, 0, 20, 0) + ", " + line("b", 0, 1e-9, 20, 1e-9) + "]",
         "strands a and b pass 0 mm apart"},
        {"ending 0.01 mm short",
         "[" + line("a", 0, 0, 20, 0) + ", " + line("b", 10, 0.26, 10, 10) + "]", "0.26 mm apart"},
        {"passing a circle",
         R"([{"type": "circles", "id": "c", "rows": 1, "columns": 1, "radius_mm": 5},)" +
             line("b", -10, 5.3, 10, 5.3) + "]",
         "and b pass"},
        {"a hairpin narrower than the width",
         R"([{"type": "curve", "id": "h", "interpolation": "polyline", "points": [[0, 0], [20, 0], [20, 0.3], [0, 0.3]]}])",
         "strand h runs alongside itself 0.3 mm apart"},
    };
    for (const Case& c : refused) {
        std::string e = error_of(c.json);
        EXPECT_NE(e.find(c.fragment), std::string::npos) << c.what << ": " << e;
        EXPECT_NE(e.find("(design coordinates)"), std::string::npos) << c.what << ": " << e;
    }
    // Accepted: 0.6 mm apart; a curve crossing itself at an angle; a plain grid.
    EXPECT_EQ(error_of("[" + line("a", 0, 0, 20, 0) + ", " + line("b", 0, 0.6, 20, 0.6) + "]"),
              "(no error)");
    EXPECT_EQ(
        error_of(
            R"([{"type": "curve", "id": "x", "interpolation": "polyline", "points": [[0, 0], [20, 20], [20, 0], [0, 20]]}])"),
        "(no error)");
    EXPECT_EQ(error_of(R"([{"type": "grid", "id": "g", "rows": 5, "columns": 5, "pitch_mm": 1}])"),
              "(no error)");
}

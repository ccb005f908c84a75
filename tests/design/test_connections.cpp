#include "core/error.hpp"
#include "design/strand_graph.hpp"

#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::design;

namespace {

StrandGraph build(const std::string& body) {
    return build_strand_graph(parse_design(R"({"pdwcam": 1, )" + body + "}", "t.json"));
}

const Crossing& at(const StrandGraph& g, double x, double y) {
    for (const auto& c : g.crossings)
        if (std::abs(c.pos.x - x) < 1e-6 && std::abs(c.pos.y - y) < 1e-6)
            return c;
    throw std::runtime_error("no crossing there");
}

std::string slider_id(const StrandGraph& g, const Crossing& c) {
    return c.slider < 0 ? "" : g.strands[c.sliding_strand()].id;
}

} // namespace

TEST(Connections, BuiltInDefaultIsFused) {
    StrandGraph g =
        build(R"("patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4}])");
    for (const auto& c : g.crossings) {
        EXPECT_EQ(c.type, ConnectionType::Fused);
        EXPECT_EQ(c.slider, -1);
    }
}

TEST(Connections, SliderFamiliesFollowThePatternFrame) {
    StrandGraph g = build(R"("patterns": [{"type": "grid", "id": "g", "rows": 2, "columns": 2,
        "pitch_mm": 4, "rotation_deg": 90, "connections": {"default": "sliding", "slider": "horizontal"}}])");
    // Rotated by 90°, the pattern's rows run along the design's y axis; they still slide.
    for (const auto& c : g.crossings)
        EXPECT_NE(slider_id(g, c).find(".row"), std::string::npos) << slider_id(g, c);
}

TEST(Connections, TwoByTwoCellRepeatsWithTopRowWrittenFirst) {
    StrandGraph g =
        build(R"("patterns": [{"type": "grid", "id": "g", "rows": 4, "columns": 4, "pitch_mm": 4,
        "connections": {"slider": "vertical", "cell": {"types": [["S", "F"], ["F", "H"]]}}}])");
    // Lattice (i, j) from the bottom-left: the bottom row of the cell is ["F", "H"].
    EXPECT_EQ(at(g, -6, -6).type, ConnectionType::Fused);   // (0, 0): F
    EXPECT_EQ(at(g, -2, -6).type, ConnectionType::Sliding); // (1, 0): H
    EXPECT_NE(slider_id(g, at(g, -2, -6)).find(".row"), std::string::npos);
    EXPECT_EQ(at(g, -6, -2).type, ConnectionType::Sliding); // (0, 1): S with the vertical slider
    EXPECT_NE(slider_id(g, at(g, -6, -2)).find(".col"), std::string::npos);
    EXPECT_EQ(at(g, -2, -2).type, ConnectionType::Fused); // (1, 1): F
    EXPECT_EQ(at(g, 2, 2).type, ConnectionType::Fused);   // (3, 3) = (1, 1) mod 2
    EXPECT_EQ(at(g, 2, -6).type, ConnectionType::Fused);  // (2, 0) = (0, 0)
}

TEST(Connections, OverridesByIdAndPositionWin) {
    StrandGraph g = build(R"("connections": {"default": "sliding", "slider": "vertical"},
        "patterns": [{"type": "grid", "id": "g", "rows": 3, "columns": 3, "pitch_mm": 4}],
        "overrides": [{"crossing": 1, "type": "fused"},
                      {"at_mm": [0.3, -0.2], "type": "sliding", "slider": "g.row2"}])");
    EXPECT_EQ(g.crossings[0].type, ConnectionType::Fused);
    EXPECT_EQ(g.crossings[1].type, ConnectionType::Sliding);
    EXPECT_EQ(slider_id(g, at(g, 0, 0)), "g.row2");
    EXPECT_EQ(slider_id(g, at(g, 4, 4)), "g.col3");
    // A position away from the origin picks the crossing nearest to it, and only that one.
    g = build(R"("connections": {"default": "fused"},
        "patterns": [{"type": "grid", "id": "g", "rows": 3, "columns": 3, "pitch_mm": 4}],
        "overrides": [{"at_mm": [4.3, -3.8], "type": "sliding", "slider": "g.row1"}])");
    for (const auto& c : g.crossings)
        EXPECT_EQ(c.type, std::abs(c.pos.x - 4) < 1e-9 && std::abs(c.pos.y + 4) < 1e-9
                              ? ConnectionType::Sliding
                              : ConnectionType::Fused)
            << c.pos.x << ", " << c.pos.y;
    EXPECT_EQ(slider_id(g, at(g, 4, -4)), "g.row1");
}

TEST(Connections, BadOverridesAreReportedWithTheirPath) {
    auto err = [](const std::string& body) {
        try {
            build(body);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    std::string grid =
        R"("patterns": [{"type": "grid", "id": "g", "rows": 2, "columns": 2, "pitch_mm": 4}], )";
    EXPECT_NE(err(grid + R"("overrides": [{"crossing": 9, "type": "fused"}])")
                  .find("/overrides/0/crossing: crossing 9 does not exist (the design has 4"),
              std::string::npos);
    EXPECT_NE(err(grid + R"("overrides": [{"at_mm": [50, 50], "type": "fused"}])")
                  .find("/overrides/0/at_mm: no crossing within 1 mm"),
              std::string::npos);
    EXPECT_NE(err(grid + R"("overrides": [{"crossing": 1, "type": "sliding", "slider": "nope"}])")
                  .find("slider \"nope\" names neither strand"),
              std::string::npos);
}

TEST(Connections, ActuationCurveSlidesItselfAndIsFusedAtItsTip) {
    StrandGraph g = build(R"("connections": {"default": "fused"}, "patterns": [
        {"type": "grid", "id": "bars", "rows": 3, "columns": 0, "pitch_mm": [4, 5], "overhang_mm": 10},
        {"type": "curve", "id": "act", "role": "actuation", "interpolation": "polyline",
         "points": [[1, -9], [1, 9]], "connections": {"default": "sliding", "tip": "fused"}}])");
    ASSERT_EQ(g.crossings.size(), 3u);
    EXPECT_EQ(g.crossings[0].type, ConnectionType::Sliding);
    EXPECT_EQ(slider_id(g, g.crossings[0]), "act");
    EXPECT_EQ(g.crossings[1].type, ConnectionType::Sliding);
    EXPECT_EQ(g.crossings[2].type, ConnectionType::Fused); // the tip: farthest along the curve
    EXPECT_EQ(g.strands.back().role, StrandRole::Actuation);
    // Listed first, across bars so long that their arc lengths at the crossings exceed the
    // curve's: the tip is still the crossing farthest along the curve.
    g = build(R"("connections": {"default": "fused"}, "patterns": [
        {"type": "curve", "id": "act", "role": "actuation", "interpolation": "polyline",
         "points": [[1, -9], [1, 9]], "connections": {"default": "sliding", "tip": "fused"}},
        {"type": "grid", "id": "bars", "rows": 3, "columns": 0, "pitch_mm": [4, 5], "overhang_mm": 40}])");
    ASSERT_EQ(g.crossings.size(), 3u);
    EXPECT_EQ(g.crossings[0].type, ConnectionType::Sliding);
    EXPECT_EQ(g.crossings[1].type, ConnectionType::Sliding);
    EXPECT_EQ(g.crossings[2].type, ConnectionType::Fused);
}

TEST(Connections, SquaresCellLocalIndicesFollowCornersAndEdges) {
    StrandGraph g = build(R"("patterns": [{"type": "squares", "id": "sq", "rows": 2, "columns": 2,
        "side_mm": 12, "overlap": 0.3, "connections": {"cell": {"types": [[["F", "F", "H", "V", "H", "V", "H", "V"]]]}}}])");
    ASSERT_EQ(g.crossings.size(), 8u);
    int fused = 0;
    for (const auto& c : g.crossings) {
        ASSERT_TRUE(c.lattice.valid);
        if (c.lattice.local < 2) {
            EXPECT_EQ(c.type, ConnectionType::Fused);
            ++fused;
            // Bottom-left corner of the interleaved square: both crossings left of and below
            // its centre (the pattern centre here).
            EXPECT_LT(c.pos.x, 0);
            EXPECT_LT(c.pos.y, 0);
        } else {
            EXPECT_EQ(c.type, ConnectionType::Sliding);
            EXPECT_NE(slider_id(g, c).find(".in"), std::string::npos)
                << "interleaved square slides";
        }
    }
    EXPECT_EQ(fused, 2);
}

// A pattern longer than the bed's diagonal cannot fit however it is placed: refused before its
// strands are generated (5 x 115 circles took 0.4 s, 3 s under ASan, to be refused by the
// planner); one that fits diagonally is not.
TEST(Connections, PatternsLongerThanTheBedDiagonalAreRefusedEarly) {
    auto compile_err = [](const std::string& json) {
        try {
            auto d = design::parse_design(json, "long.json");
            (void)design::build_strand_graph(d);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    std::string e = compile_err(R"({"pdwcam": 1, "patterns": [{"type": "circles", "rows": 5,
        "columns": 115, "radius_mm": 8, "overlap": 0.1}]})");
    EXPECT_NE(e.find("more than the diagonal of prusa-mk3s's bed"), std::string::npos) << e;
    EXPECT_NE(e.find("/patterns/0/radius_mm"), std::string::npos) << e;
    // 21 circles of r = 8 at 10 % overlap span 320 mm: under the 326.5 mm diagonal.
    e = compile_err(R"({"pdwcam": 1, "patterns": [{"type": "circles", "rows": 1,
        "columns": 21, "radius_mm": 8, "overlap": 0.1}]})");
    EXPECT_EQ(e, "(no error)");
}

#include "core/error.hpp"
#include "design/design.hpp"

#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::design;

namespace {

std::string error_of(const std::string& json) {
    try {
        parse_design(json, "d.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

const char* GRID =
    R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 4, "pitch_mm": 4}]})";

} // namespace

TEST(DesignJson, ParsesAGridWithDefaults) {
    Design d = parse_design(GRID, "dir/my-grid.json");
    EXPECT_EQ(d.name, "my-grid");
    ASSERT_EQ(d.patterns.size(), 1u);
    const auto& g = std::get<GridPattern>(d.patterns[0].shape);
    EXPECT_EQ(g.rows, 3);
    EXPECT_EQ(g.columns, 4);
    EXPECT_DOUBLE_EQ(g.pitch_x_mm, 4);
    EXPECT_DOUBLE_EQ(g.pitch_y_mm, 4);
    EXPECT_DOUBLE_EQ(g.overhang_mm, 2);
    EXPECT_EQ(d.patterns[0].id, "grid1");
    EXPECT_EQ(d.design_dir, "dir");
}

TEST(DesignJson, SyntaxErrorsGiveLineAndColumn) {
    std::string e = error_of("{\n  \"pdwcam\": 1,\n  \"patterns\": [}\n");
    EXPECT_NE(e.find("d.json:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("invalid JSON"), std::string::npos) << e;
}

TEST(DesignJson, UnknownKeysSuggestTheNearestValidKey) {
    std::string e = error_of(
        R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 4, "pich_mm": 4}]})");
    EXPECT_NE(e.find("/patterns/0"), std::string::npos) << e;
    EXPECT_NE(e.find("did you mean \"pitch_mm\""), std::string::npos) << e;
    e = error_of(
        R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 4, "pitch_mm": 4, "overhang": 1}]})");
    EXPECT_NE(
        e.find("/patterns/0/overhang: unknown key \"overhang\"; did you mean \"overhang_mm\"?"),
        std::string::npos)
        << e;
    e = error_of(R"({"pdwcam": 1, "patterns": [], "patern": 3})");
    EXPECT_NE(e.find("at least one pattern"), std::string::npos) << e;
}

TEST(DesignJson, WrongTypesAndBadNumbersNameThePath) {
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": "3", "columns": 4, "pitch_mm": 4}]})")
            .find("/patterns/0/rows: expected an integer, got a string"),
        std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 4, "pitch_mm": -4}]})")
            .find("/patterns/0/pitch_mm: must be positive"),
        std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 4, "pitch_mm": 0}]})")
            .find("must be positive"),
        std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 4, "pitch_mm": 1e999}]})")
            .find("d.json"),
        std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2.5, "columns": 4, "pitch_mm": 4}]})")
            .find("expected an integer"),
        std::string::npos);
    EXPECT_NE(error_of(R"({"pdwcam": 1, "patterns": [{"type": "circle", "rows": 2}]})")
                  .find("did you mean \"circles\""),
              std::string::npos);
}

TEST(DesignJson, MissingRequiredFields) {
    EXPECT_NE(error_of(R"({"patterns": []})").find("missing \"pdwcam\""), std::string::npos);
    EXPECT_NE(error_of(R"({"pdwcam": 2, "patterns": []})").find("version 2 is not supported"),
              std::string::npos);
    EXPECT_NE(error_of(R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "pitch_mm": 4}]})")
                  .find("/patterns/0: missing required key \"columns\""),
              std::string::npos);
    EXPECT_NE(error_of(R"({"pdwcam": 1, "patterns": [{"rows": 3}]})").find("\"type\""),
              std::string::npos);
}

TEST(DesignJson, ConnectionsCellsAndOverrides) {
    Design d = parse_design(R"({"pdwcam": 1,
      "connections": {"default": "sliding", "slider": "horizontal"},
      "patterns": [{"type": "grid", "id": "g", "rows": 4, "columns": 4, "pitch_mm": 4,
                    "connections": {"cell": {"types": [["F", "S"], ["H", "V"]]}}}],
      "overrides": [{"crossing": 3, "type": "fused"}, {"at_mm": [1, 2], "type": "sliding", "slider": "g.row1"}]})",
                            "d.json");
    ASSERT_TRUE(d.patterns[0].connections.cell);
    const auto& cell = *d.patterns[0].connections.cell;
    EXPECT_EQ(cell.columns, 2);
    EXPECT_EQ(cell.rows, 2);
    // Written top row first, stored bottom row first.
    EXPECT_EQ(cell.types[0][0][0].type, ConnectionType::Sliding);
    EXPECT_EQ(cell.types[0][0][0].slider->kind, SliderRule::Kind::Horizontal);
    EXPECT_EQ(cell.types[1][0][0].type, ConnectionType::Fused);
    ASSERT_EQ(d.overrides.size(), 2u);
    EXPECT_EQ(*d.overrides[0].crossing_id, 3);
    EXPECT_EQ(d.overrides[1].spec.slider->name, "g.row1");

    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4,
                 "connections": {"cell": {"types": [["F", "X"]]}}}]})")
            .find("/patterns/0/connections/cell/types/0/1: unknown connection code \"X\""),
        std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4}],
                 "overrides": [{"type": "fused"}]})")
            .find("exactly one of the two"),
        std::string::npos);
}

TEST(DesignJson, CurvesNeedEnoughDistinctPoints) {
    EXPECT_NE(error_of(R"({"pdwcam": 1, "patterns": [{"type": "curve", "points": [[0, 0]]}]})")
                  .find("at least 2 points"),
              std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "curve", "closed": true, "points": [[0, 0], [1, 0]]}]})")
            .find("at least 3 points"),
        std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "curve", "points": [[0, 0], [0, 0], [1, 1]]}]})")
            .find("/patterns/0/points/1: repeats the previous point"),
        std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "a", "rows": 2, "columns": 2, "pitch_mm": 4},
                                                    {"type": "grid", "id": "a", "rows": 2, "columns": 2, "pitch_mm": 4}]})")
            .find("duplicate pattern id"),
        std::string::npos);
}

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
    EXPECT_DOUBLE_EQ(g.overhang_mm, 5);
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

// Pattern ids: letters, digits, '_' and '-' (strands are named "<id>.row1" and so on, so no
// '.'); each id once, whichever two patterns repeat it.
TEST(DesignJson, PatternIdsAreWordsAndUnique) {
    auto with_ids = [](const std::string& a, const std::string& b, const std::string& c) {
        auto grid = [](const std::string& id, int at) {
            return R"({"type": "grid", "id": ")" + id + R"(", "rows": 1, "columns": 1,
                "pitch_mm": 4, "offset_mm": [)" +
                   std::to_string(at) + ", 0]}";
        };
        return R"({"pdwcam": 1, "patterns": [)" + grid(a, 0) + ", " + grid(b, 20) + ", " +
               grid(c, 40) + "]}";
    };
    EXPECT_EQ(error_of(with_ids("left_bar-2", "B", "c3")), "(no error)");
    for (const char* bad : {"a.b", "a b", "a/b"}) {
        const std::string e = error_of(with_ids("a", bad, "c"));
        EXPECT_NE(e.find("/patterns/1/id"), std::string::npos) << bad << ": " << e;
        EXPECT_NE(e.find("may contain only letters, digits, '_' and '-'"), std::string::npos)
            << bad << ": " << e;
    }
    const std::string e = error_of(with_ids("a", "b", "b"));
    EXPECT_NE(e.find("/patterns/2/id: duplicate pattern id \"b\" (also /patterns/1)"),
              std::string::npos)
        << e;
}

TEST(DesignJson, SimulationBlock) {
    auto with = [](const std::string& sim) {
        return std::string(R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 4,
          "pitch_mm": 4}], "simulation": )") +
               sim + "}";
    };
    Design d = parse_design(with(R"({"steps": 4, "model": "3d", "max_edge_mm": 0.5,
        "fix": [{"region": {"min_mm": [-1, -2], "max_mm": [1, 2]}, "strands": ["grid1"],
                 "rotations": false}],
        "displace": [{"at_mm": [3, 0], "by_mm": [1, 2]}],
        "forces": [{"at_mm": [0, 0], "force_N": [0, 0, -1]}],
        "axial_forces": [{"strand": "grid1.row1", "end": "end", "force_N": -2}]})"),
                            "d.json");
    ASSERT_TRUE(d.simulation);
    const auto& s = *d.simulation;
    EXPECT_EQ(s.steps, 4);
    EXPECT_EQ(s.model, SimModel::Full3D);
    EXPECT_DOUBLE_EQ(s.max_edge_mm, 0.5);
    ASSERT_EQ(s.fix.size(), 1u);
    EXPECT_FALSE(s.fix[0].rotations);
    EXPECT_EQ(s.fix[0].where.strands, std::vector<std::string>{"grid1"});
    // Every strand a selector lists is kept, in order.
    const Design two = parse_design(
        with(R"({"fix": [{"at_mm": [0, 0], "strands": ["grid1.row1", "grid1.col2", "grid1"]}]})"),
        "d.json");
    EXPECT_EQ(two.simulation->fix[0].where.strands,
              (std::vector<std::string>{"grid1.row1", "grid1.col2", "grid1"}));
    // And every entry of each list.
    const Design many = parse_design(with(R"({"fix": [{"at_mm": [0, 0]}, {"at_mm": [4, 0]}],
        "displace": [{"at_mm": [0, 4], "by_mm": [1, 0]}, {"at_mm": [4, 4], "by_mm": [0, 1]},
                     {"at_mm": [8, 4], "by_mm": [1, 1]}]})"),
                                     "d.json");
    ASSERT_EQ(many.simulation->fix.size(), 2u);
    EXPECT_DOUBLE_EQ(many.simulation->fix[1].where.at_mm->x, 4);
    ASSERT_EQ(many.simulation->displace.size(), 3u);
    EXPECT_DOUBLE_EQ(many.simulation->displace[2].by_mm.y, 1);
    EXPECT_DOUBLE_EQ(s.fix[0].where.region->y_max, 2);
    EXPECT_DOUBLE_EQ(s.displace[0].by_mm.y, 2);
    EXPECT_DOUBLE_EQ(s.displace[0].by_mm.z, 0);
    EXPECT_DOUBLE_EQ(s.forces[0].force_n.z, -1);
    EXPECT_FALSE(s.axial_forces[0].at_start);
    EXPECT_TRUE(s.axial_forces[0].guided);
    EXPECT_DOUBLE_EQ(s.axial_forces[0].force_n, -2);

    auto has = [](const std::string& e, const std::string& frag) {
        return e.find(frag) != std::string::npos;
    };
    std::string e =
        error_of(with(R"({"fix": [{"region": {"min_mm": [1, 0], "max_mm": [0, 1]}}]})"));
    EXPECT_TRUE(has(e, "/simulation/fix/0/region/max_mm")) << e;
    e = error_of(
        with(R"({"fix": [{"at_mm": [0, 0], "region": {"min_mm": [0, 0], "max_mm": [1, 1]}}]})"));
    EXPECT_TRUE(has(e, "exactly one of")) << e;
    e = error_of(with(R"({"displace": [{"at_mm": [0, 0]}]})"));
    EXPECT_TRUE(has(e, "/simulation/displace/0") && has(e, "by_mm")) << e;
    e = error_of(with(R"({"forces": [{"at_mm": [0, 0], "force_N": [1]}]})"));
    EXPECT_TRUE(has(e, "/simulation/forces/0/force_N")) << e;
    e = error_of(with(R"({"model": "2d"})"));
    EXPECT_TRUE(has(e, "/simulation/model")) << e;
    e = error_of(with(R"({"fix": [{"at_mm": [0, 0], "rotation": false}]})"));
    EXPECT_TRUE(has(e, "rotations")) << e; // the nearest valid key
    e = error_of(with(R"({"steps": 0})"));
    EXPECT_TRUE(has(e, "/simulation/steps")) << e;
    e = error_of(with(R"({"fix": [{"at_mm": [0, 0], "strands": [3]}]})"));
    EXPECT_TRUE(has(e, "/simulation/fix/0/strands/0")) << e;
}

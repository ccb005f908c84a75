#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "presets/presets.hpp"

#include <filesystem>
#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::presets;

namespace {
std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}
} // namespace

TEST(Presets, EmbeddedPresetsAreListedAndParse) {
    auto list = PresetLibrary::list();
    auto has = [&](const std::string& kind, const std::string& name) {
        for (const auto& p : list)
            if (p.kind == kind && p.name == name)
                return true;
        return false;
    };
    EXPECT_TRUE(has("printer", "prusa-mk3s"));
    EXPECT_TRUE(has("material", "pla"));
    EXPECT_TRUE(has("process", "pdw-paper"));
    Printer p = PresetLibrary::printer("\"prusa-mk3s\"", "d.json", "/printer", "");
    EXPECT_DOUBLE_EQ(p.bed_x.max, 250);
    EXPECT_DOUBLE_EQ(p.limit_y.min, -4);
    EXPECT_DOUBLE_EQ(p.limit_y.max, 212.5);
    EXPECT_DOUBLE_EQ(p.max_feed_mm_per_s.z, 12);
    Material m = PresetLibrary::material("\"pla\"", "d.json", "/material", "");
    EXPECT_DOUBLE_EQ(m.nozzle_temp_c, 180);
    EXPECT_DOUBLE_EQ(m.bed_temp_c, 60);
    Process pr = PresetLibrary::process("{}", "d.json", "/process", "");
    EXPECT_EQ(pr.name, "pdw-paper");
    EXPECT_DOUBLE_EQ(pr.strand_width_mm, 0.5);
    EXPECT_DOUBLE_EQ(pr.channel_height_mm, 1.0); // 2 x strand width
    EXPECT_DOUBLE_EQ(pr.strand_feed_mm_per_min, 600);
    EXPECT_DOUBLE_EQ(pr.channel_feed_mm_per_min, 300);
}

// An embedded preset can inherit another: pdw-authors is pdw-paper with the authors' 12 mm
// anchors and 0.5 mm of air under lifted sliders; a design names it like any other preset.
TEST(Presets, TheAuthorsProcessInheritsThePaperOne) {
    Process a = PresetLibrary::process("\"pdw-authors\"", "d.json", "/process", "");
    Process paper = PresetLibrary::process("{}", "d.json", "/process", "");
    EXPECT_EQ(a.name, "pdw-authors");
    EXPECT_DOUBLE_EQ(a.anchor_mm, 12);
    EXPECT_DOUBLE_EQ(a.lift_gap_mm, 0.5);
    EXPECT_NE(a.anchor_mm, paper.anchor_mm);
    EXPECT_DOUBLE_EQ(a.strand_width_mm, paper.strand_width_mm);
    EXPECT_DOUBLE_EQ(a.channel_feed_mm_per_min, paper.channel_feed_mm_per_min);
    Process over = PresetLibrary::process(R"({"inherits": "pdw-authors", "anchor_mm": 8})",
                                          "d.json", "/process", "");
    EXPECT_DOUBLE_EQ(over.anchor_mm, 8);
    EXPECT_DOUBLE_EQ(over.lift_gap_mm, 0.5);
}

TEST(Presets, ProcessOverridesInheritThePaperValues) {
    Process pr = PresetLibrary::process(
        R"({"strand_width_mm": 0.6, "channel_feed_mm_per_min": 200})", "d.json", "/process", "");
    EXPECT_DOUBLE_EQ(pr.strand_width_mm, 0.6);
    EXPECT_DOUBLE_EQ(pr.channel_height_mm, 1.2);
    EXPECT_DOUBLE_EQ(pr.channel_feed_mm_per_min, 200);
    EXPECT_DOUBLE_EQ(pr.strand_feed_mm_per_min, 600);
    EXPECT_EQ(pr.name, "pdw-paper+overrides");
    EXPECT_NE(error_of([] {
                  PresetLibrary::process(R"({"strand_widht_mm": 0.6})", "d.json", "/process", "");
              }).find("did you mean \"strand_width_mm\""),
              std::string::npos);
    EXPECT_NE(error_of([] {
                  PresetLibrary::process(R"({"channel_max_height_mm": 0.8})", "d.json", "/process",
                                         "");
              }).find("can enclose a lifted strand"),
              std::string::npos);
}

TEST(Presets, UnknownNamesSuggestAndFilesInherit) {
    std::string e =
        error_of([] { PresetLibrary::printer("\"prusa-mk3\"", "d.json", "/printer", ""); });
    EXPECT_NE(
        e.find(
            "d.json: /printer: unknown printer preset \"prusa-mk3\"; did you mean \"prusa-mk3s\"?"),
        std::string::npos)
        << e;
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_presets";
    fs::create_directories(dir);
    write_file_atomically(
        (dir / "tall.json").string(),
        R"({"kind": "printer", "inherits": "prusa-mk3s", "name": "tall", "max_height_mm": 180})");
    Printer p = PresetLibrary::printer("\"tall.json\"", "d.json", "/printer", dir.string());
    EXPECT_EQ(p.name, "tall");
    EXPECT_DOUBLE_EQ(p.max_height_mm, 180);
    EXPECT_DOUBLE_EQ(p.bed_x.max, 250);
    write_file_atomically(
        (dir / "bad.json").string(),
        R"({"kind": "printer", "inherits": "prusa-mk3s", "bed_mm": {"x": [0, 300], "y": [0, 210]}})");
    e = error_of(
        [&] { PresetLibrary::printer("\"bad.json\"", "d.json", "/printer", dir.string()); });
    EXPECT_NE(e.find("inside the travel limits"), std::string::npos) << e;
    e = error_of(
        [&] { PresetLibrary::printer("\"missing.json\"", "d.json", "/printer", dir.string()); });
    EXPECT_NE(e.find("cannot read"), std::string::npos) << e;
    e = error_of(
        [] { PresetLibrary::material(R"({"kind": "printer"})", "d.json", "/material", ""); });
    EXPECT_NE(e.find("expected a material preset"), std::string::npos) << e;
    // Files inheriting from each other: the message names the cycle.
    write_file_atomically((dir / "a.json").string(),
                          R"({"kind": "printer", "inherits": "b.json"})");
    write_file_atomically((dir / "b.json").string(),
                          R"({"kind": "printer", "inherits": "a.json"})");
    e = error_of([&] { PresetLibrary::printer("\"a.json\"", "d.json", "/printer", dir.string()); });
    EXPECT_NE(e.find("preset inheritance cycle: "), std::string::npos) << e;
    EXPECT_NE(e.find("a.json -> "), std::string::npos) << e;
    EXPECT_NE(e.find("b.json -> "), std::string::npos) << e;
    fs::remove_all(dir);
}

TEST(Presets, TemplatesExpandKnownPlaceholdersOnly) {
    std::vector<std::pair<std::string, std::string>> vars = {{"nozzle_temp_c", "180"}};
    EXPECT_EQ(presets::expand_template("M109 S{nozzle_temp_c}", vars, "p"), "M109 S180");
    EXPECT_NE(error_of([&] {
                  presets::expand_template("M109 S{nozzle_temp}", vars, "p");
              }).find("did you mean {nozzle_temp_c}"),
              std::string::npos);
    EXPECT_NE(error_of([&] {
                  presets::expand_template("M109 S{nozzle", vars, "p");
              }).find("unterminated"),
              std::string::npos);
}

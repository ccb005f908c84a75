// Golden G-code for a small design. To regenerate after an intended change:
//   PDWCAM_UPDATE_GOLDEN=1 ctest --preset release -R Golden
// then review the diff of tests/golden/small-grid.gcode before committing.
#include "core/atomic_file.hpp"
#include "gcode/compile.hpp"
#include "job/job.hpp"
#include "presets/presets.hpp"
#include "support/gcode_model.hpp"

#include <cstdlib>
#include <gtest/gtest.h>
#include <iterator>
#include <random>
#include <string>

using namespace pdw;

TEST(Golden, SmallGridMatchesTheGoldenFileByteForByte) {
    std::string design = std::string(PDWCAM_SOURCE_DIR) + "/tests/golden/small-grid.json";
    std::string golden = std::string(PDWCAM_SOURCE_DIR) + "/tests/golden/small-grid.gcode";
    std::string text = job::compile(design::load_design(design)).gcode.text;
    if (const char* up = std::getenv("PDWCAM_UPDATE_GOLDEN"); up && std::string(up) == "1") {
        write_file_atomically(golden, text);
        GTEST_SKIP() << "golden file rewritten: " << golden;
    }
    std::string expected = read_file(golden);
    if (text != expected) {
        // Report the first differing line.
        std::size_t line = 1, i = 0;
        while (i < text.size() && i < expected.size() && text[i] == expected[i])
            line += text[i++] == '\n';
        FAIL() << "output differs from " << golden << " at line " << line
               << " (PDWCAM_UPDATE_GOLDEN=1 regenerates it)";
    }
}

TEST(Golden, SameInputGivesByteIdenticalOutput) {
    for (const auto& f : test::example_files()) {
        auto d = design::load_design(f);
        EXPECT_EQ(job::compile(d).gcode.text, job::compile(d).gcode.text) << f;
    }
}

// User text cannot inject G-code: for random design names (control characters, newlines,
// separators, semicolons), every line that is not a comment is the same as with a plain name.
TEST(Golden, DesignNamesCannotInjectCommands) {
    const std::string path = std::string(PDWCAM_SOURCE_DIR) + "/tests/golden/small-grid.json";
    auto commands = [](const std::string& text) {
        std::string out;
        std::size_t start = 0;
        while (start < text.size()) {
            std::size_t end = text.find('\n', start);
            if (end == std::string::npos)
                end = text.size();
            if (text[start] != ';')
                out.append(text, start, end - start + 1);
            start = end + 1;
        }
        return out;
    };
    design::Design base = design::load_design(path);
    const std::string expected = commands(job::compile(base).gcode.text);
    std::mt19937 rng(99);
    const std::string pieces[] = {"\n",
                                  "\r",
                                  std::string(1, '\0'),
                                  "\t",
                                  "\xE2\x80\xA8",
                                  ";",
                                  "G28",
                                  "M104 S290",
                                  " ",
                                  "(",
                                  ")",
                                  "\x7f",
                                  "name"};
    for (int trial = 0; trial < 40; ++trial) {
        design::Design d = base;
        d.name.clear();
        for (int k = 0; k < 8; ++k)
            d.name += pieces[rng() % std::size(pieces)];
        const std::string text = job::compile(d).gcode.text;
        ASSERT_EQ(commands(text), expected) << "name " << testing::PrintToString(d.name);
    }
}

// Every embedded printer: a sliding design compiles for it and pdwcam's lint of the file (start
// G-code, purge line, toolpath, end G-code) finds nothing; the file checks the printer's model
// and nozzle, levels the bed and purges inside the purge area the preset names.
TEST(Printers, EveryEmbeddedPrinterCompilesToAFileItsLintFindsClean) {
    const std::string path = std::string(PDWCAM_SOURCE_DIR) + "/tests/golden/small-grid.json";
    int printers = 0;
    for (const auto& info : presets::PresetLibrary::list()) {
        if (info.kind != "printer")
            continue;
        ++printers;
        design::PresetChoice choice;
        choice.printer = info.name;
        gcode::CompileResult r = job::compile(design::load_design(path, choice));
        EXPECT_EQ(r.gcode.lint.errors, 0u) << info.name;
        EXPECT_EQ(r.gcode.lint.warnings, 0u) << info.name;
        const presets::Printer& pr = r.presets.printer;
        const std::string& g = r.gcode.text;
        EXPECT_NE(g.find("M862.3 P \"" + pr.model + "\""), std::string::npos) << info.name;
        EXPECT_NE(g.find("M862.1 P0.4"), std::string::npos) << info.name;
        EXPECT_TRUE(g.find("\nG29") != std::string::npos || g.find("\nG80") != std::string::npos)
            << info.name << ": no mesh bed levelling";
        EXPECT_EQ(g.find('{'), std::string::npos) << info.name << ": unexpanded placeholder";
        EXPECT_GT(r.gcode.lint.stats.leveling_s, 0) << info.name;
        // The toolpath starts where the start G-code leaves the nozzle, inside the purge area.
        EXPECT_TRUE(pr.purge_x.contains(pr.position_after_start.x) &&
                    pr.purge_y.contains(pr.position_after_start.y))
            << info.name;
    }
    EXPECT_GE(printers, 6) << "MK3S, MK4, MK4S, CORE One, XL, MINI";
}

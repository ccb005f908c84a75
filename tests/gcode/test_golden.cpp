// Golden G-code for a small design. To regenerate after an intended change:
//   PDWCAM_UPDATE_GOLDEN=1 ctest --preset release -R Golden
// then review the diff of tests/golden/small-grid.gcode before committing.
#include "core/atomic_file.hpp"
#include "gcode/compile.hpp"
#include "support/gcode_model.hpp"

#include <cstdlib>
#include <gtest/gtest.h>

using namespace pdw;

TEST(Golden, SmallGridMatchesTheGoldenFileByteForByte) {
    std::string design = std::string(PDWCAM_SOURCE_DIR) + "/tests/golden/small-grid.json";
    std::string golden = std::string(PDWCAM_SOURCE_DIR) + "/tests/golden/small-grid.gcode";
    std::string text = gcode::compile_design(design::load_design(design)).gcode.text;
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
        EXPECT_EQ(gcode::compile_design(d).gcode.text, gcode::compile_design(d).gcode.text) << f;
    }
}

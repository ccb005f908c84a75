// libFuzzer target: arbitrary bytes through the G-code reader and every lint rule, fed in
// chunks whose sizes come from the input, so line-splitting across chunk borders is exercised.
// Build: cmake --preset fuzz && cmake --build build/fuzz --target fuzz_lint
// Run:   build/fuzz/fuzz/fuzz_lint -runs=1000000 fuzz/corpus
#include "gcode/lint.hpp"
#include "gcode/reader.hpp"

#include <cstdint>
#include <sstream>
#include <string>

using namespace pdw::gcode;

namespace {
const LintOptions& options() {
    static const LintOptions o = [] {
        LintOptions x;
        x.printer = presets::PresetLibrary::printer("\"prusa-mk3s\"", "fuzz", "", "");
        x.material = presets::PresetLibrary::material("\"pla\"", "fuzz", "", "");
        x.keep_per_rule = 50;
        return x;
    }();
    return o;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // 1. The reader alone, in chunks of 1..64 bytes chosen by the first byte.
    std::size_t chunk = size ? (data[0] % 64) + 1 : 1;
    std::uint64_t lines = 0;
    GcodeReader reader([&](const GcodeLine& g) { lines += g.number > 0; }, [](const ReadIssue&) {});
    for (std::size_t i = 0; i < size; i += chunk)
        reader.feed(reinterpret_cast<const char*>(data) + i, std::min(chunk, size - i));
    reader.finish();
    // 2. The whole linter, and both report formats.
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    LintReport r = lint_stream(in, options());
    std::string text = format_lint_text(r, "fuzz.gcode", 5);
    std::string json = format_lint_json(r, "fuzz.gcode");
    if (text.empty() || json.empty() || lines > size + 1)
        __builtin_trap();
    return 0;
}

#pragma once
// `pdwcam lint`: printer-aware checks of any G-code, and print statistics. Streaming: reads files
// of any size with memory bounded by the deposit model's window (see docs/lint.md).

#include "core/geometry.hpp"
#include "gcode/lint_rules.hpp"
#include "presets/presets.hpp"

#include <cstdint>
#include <istream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace pdw::gcode {

struct Diagnostic {
    std::uint64_t line = 0;
    std::string rule; ///< stable id, e.g. "E002"
    Severity severity = Severity::Error;
    std::string message;
};

struct RoleStats {
    double time_s = 0, filament_mm = 0;
    std::uint64_t moves = 0;
};

struct LintStats {
    double motion_time_s = 0; ///< trapezoidal planner with the firmware's lookahead
    double naive_time_s = 0;  ///< sum of move length / feed (clamped to the machine maxima)
    double heating_s = 0, homing_s = 0, leveling_s = 0, dwell_s = 0;
    double filament_mm = 0, filament_cm3 = 0, filament_g = 0;
    Box2 extrusion_bbox = Box2::empty();
    Box2 travel_bbox = Box2::empty();
    double z_min = 1e300, z_max = -1e300;
    std::uint64_t lines = 0, bytes = 0, moves = 0;
    std::map<std::string, RoleStats> by_role; ///< by ;TYPE: (empty name: none given)
    std::uint64_t deposits_pruned = 0;        ///< deposit segments dropped below the Z window
};

struct LintOptions {
    presets::Printer printer;
    presets::Material material;
    std::set<std::string> ignore; ///< rule ids not to report
    /// Diagnostics kept per rule (the rest are counted); bounds memory on pathological files.
    std::size_t keep_per_rule = 1000;
};

struct LintReport {
    std::vector<Diagnostic> diagnostics; ///< in line order per rule family
    std::map<std::string, std::uint64_t> count_by_rule;
    std::uint64_t errors = 0, warnings = 0;
    LintStats stats;
};

/// Lints a stream. Never throws on content; I/O errors surface from the stream.
LintReport lint_stream(std::istream& in, const LintOptions& options);
/// Lints a file. Throws IoError if it cannot be read.
LintReport lint_file(const std::string& path, const LintOptions& options);

/// Compiler-style text: "file:line: error E002: message", then a summary and statistics.
std::string format_lint_text(const LintReport& r, const std::string& file, std::size_t max_shown);
/// The report as JSON: {"errors": [...], "warnings": [...], "stats": {...}}.
std::string format_lint_json(const LintReport& r, const std::string& file);

} // namespace pdw::gcode

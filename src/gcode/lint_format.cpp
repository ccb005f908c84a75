// Lint report output: compiler-style text and JSON.
#include "core/output.hpp"
#include "core/text.hpp"
#include "gcode/estimate.hpp"
#include "gcode/lint.hpp"

#include <cstdio>

namespace pdw::gcode {

namespace {

/// The role of moves before any ";TYPE:" comment, in text and JSON alike.
constexpr const char* NO_TYPE = "(no ;TYPE:)";

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        case '\r':
            out += "\\r";
            break;
        default:
            if (c < 0x20 || c >= 0x7f) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out += buf;
            } else {
                out += static_cast<char>(c);
            }
        }
    }
    return out + "\"";
}

std::string num(double v, int d = 3) {
    return std::isfinite(v) ? format_fixed(v, d) : "null";
}

std::string bbox_json(const Box2& b) {
    if (b.is_empty())
        return "null";
    return "{\"x_min\": " + num(b.x_min) + ", \"y_min\": " + num(b.y_min) +
           ", \"x_max\": " + num(b.x_max) + ", \"y_max\": " + num(b.y_max) + "}";
}

std::string bbox_text(const Box2& b) {
    if (b.is_empty())
        return "none";
    return "X " + format_fixed(b.x_min, 2) + " .. " + format_fixed(b.x_max, 2) + ", Y " +
           format_fixed(b.y_min, 2) + " .. " + format_fixed(b.y_max, 2);
}

} // namespace

std::string format_lint_text(const LintReport& r, const std::string& file, std::size_t max_shown) {
    std::string out;
    std::map<std::string, std::size_t> shown;
    for (const auto& d : r.diagnostics) {
        if (shown[d.rule]++ >= max_shown)
            continue;
        out += file + ":" + std::to_string(d.line) + ": " +
               (d.severity == Severity::Error ? "error " : "warning ") + d.rule + ": " + d.message +
               "\n";
    }
    for (const auto& [rule, n] : r.count_by_rule)
        if (n > max_shown)
            out += file + ": ... and " + std::to_string(n - max_shown) + " more " + rule + "\n";
    const LintStats& s = r.stats;
    out += file + ": " + std::to_string(r.errors) + " error" + (r.errors == 1 ? "" : "s") + ", " +
           std::to_string(r.warnings) + " warning" + (r.warnings == 1 ? "" : "s") + "\n";
    out += "  motion time   " + format_duration(s.motion_time_s) + " (" +
           format_fixed(s.motion_time_s, 1) + " s; length / feed " +
           format_fixed(s.naive_time_s, 1) + " s)\n";
    out += "  not in it     heating ~" + format_duration(s.heating_s) + ", homing ~" +
           format_duration(s.homing_s) + ", levelling ~" + format_duration(s.leveling_s) +
           ", dwell " + format_duration(s.dwell_s) + "\n";
    out += "  filament      " + format_fixed(s.filament_mm, 1) + " mm, " +
           format_fixed(s.filament_cm3, 3) + " cm3, " + format_fixed(s.filament_g, 2) + " g\n";
    out += "  extrusion     " + bbox_text(s.extrusion_bbox) + "\n";
    out += "  travel        " + bbox_text(s.travel_bbox) + "\n";
    for (const auto& [role, rs] : s.by_role)
        out += "  " + (role.empty() ? std::string(NO_TYPE) : role) + ": " +
               std::to_string(rs.moves) + " moves, " + format_duration(rs.time_s) + ", " +
               format_fixed(rs.filament_mm, 1) + " mm\n";
    return out;
}

std::string format_lint_json(const LintReport& r, const std::string& file) {
    auto list = [&](Severity sev) {
        std::string out = "[";
        bool first = true;
        for (const auto& d : r.diagnostics) {
            if (d.severity != sev)
                continue;
            out += first ? "\n    " : ",\n    ";
            first = false;
            out += "{\"line\": " + std::to_string(d.line) + ", \"rule\": " + json_string(d.rule) +
                   ", \"severity\": " + json_string(sev == Severity::Error ? "error" : "warning") +
                   ", \"message\": " + json_string(d.message) + "}";
        }
        return out + (first ? "]" : "\n  ]");
    };
    const LintStats& s = r.stats;
    std::string roles = "{";
    bool first = true;
    for (const auto& [role, rs] : s.by_role) {
        roles += (first ? "" : ", ") + json_string(role.empty() ? NO_TYPE : role) +
                 ": {\"moves\": " + std::to_string(rs.moves) + ", \"time_s\": " + num(rs.time_s) +
                 ", \"filament_mm\": " + num(rs.filament_mm) + "}";
        first = false;
    }
    roles += "}";
    std::string counts = "{";
    first = true;
    for (const auto& [rule, n] : r.count_by_rule) {
        counts += (first ? "" : ", ") + json_string(rule) + ": " + std::to_string(n);
        first = false;
    }
    counts += "}";
    return "{\n  \"pdwcam_output\": " + output_tag_json("lint") +
           ",\n  \"file\": " + json_string(file) + ",\n  \"printer\": " + json_string(r.printer) +
           ",\n  \"material\": " + json_string(r.material) +
           ",\n  \"errors\": " + list(Severity::Error) +
           ",\n  \"warnings\": " + list(Severity::Warning) + ",\n  \"counts\": " + counts +
           ",\n  \"stats\": {\n    \"print_time_s\": " + num(s.motion_time_s) +
           ",\n    \"length_over_feed_s\": " + num(s.naive_time_s) +
           ",\n    \"heating_s\": " + num(s.heating_s) + ",\n    \"homing_s\": " + num(s.homing_s) +
           ",\n    \"leveling_s\": " + num(s.leveling_s) + ",\n    \"dwell_s\": " + num(s.dwell_s) +
           ",\n    \"filament_mm\": " + num(s.filament_mm) +
           ",\n    \"filament_cm3\": " + num(s.filament_cm3, 4) +
           ",\n    \"filament_g\": " + num(s.filament_g, 4) +
           ",\n    \"bbox\": {\"extrusion\": " + bbox_json(s.extrusion_bbox) +
           ", \"travel\": " + bbox_json(s.travel_bbox) +
           "},\n    \"lines\": " + std::to_string(s.lines) +
           ",\n    \"moves\": " + std::to_string(s.moves) + ",\n    \"by_role\": " + roles +
           "\n  }\n}\n";
}

} // namespace pdw::gcode

#include "gcode/compile.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "gcode/lint.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace pdw::gcode {

namespace {

/// Lines [first, last] of the written file (1-based); empty when first > last.
struct GcodeSpan {
    std::uint64_t first = 1, last = 0;
    bool contains(std::uint64_t line) const { return line >= first && line <= last; }
};

/// The lines between the first line containing `from` and the line `to` (writer.hpp's
/// markers; `to` empty: to the end of the file).
GcodeSpan preset_span(const std::string& text, std::string_view from, std::string_view to) {
    GcodeSpan span;
    std::uint64_t line = 1;
    bool inside = false;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t nl = text.find('\n', pos);
        std::string_view l(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
        if (inside && !to.empty() && l == to)
            break;
        if (inside)
            span.last = line;
        if (!inside && l.find(from) != std::string_view::npos) {
            inside = true;
            span.first = line + 1;
        }
        pos = nl == std::string::npos ? text.size() : nl + 1;
        ++line;
    }
    return span;
}

} // namespace

CompileResult compile_design(const design::Design& d, design::StrandGraph graph, bool self_lint) {
    CompileResult r;
    r.presets = d.presets;
    r.graph = std::move(graph);
    r.toolpath = plan_toolpath(d, r.graph, r.presets);
    JobInfo job;
    job.design_name = d.name;
    job.design_file = std::filesystem::path(d.file).filename().string();
    job.strands = static_cast<int>(r.graph.strands.size());
    job.crossings = static_cast<int>(r.graph.crossings.size());
    for (const auto& c : r.graph.crossings)
        (c.type == design::ConnectionType::Fused ? job.fused : job.sliding)++;
    r.gcode = write_gcode(r.toolpath, r.presets, job);
    if (self_lint) {
        // Our own output must pass our own linter (the writer linted it for its header
        // figures): an error is the preset's (below, exit 2) or a bug of ours (exit 3), and
        // never a file on disk.
        const LintReport& lr = r.gcode.lint;
        if (lr.errors > 0) {
            // Errors inside the printer's own start or end G-code are the preset's: bad input
            // (a user's preset file or PrusaSlicer profile), named as such. So are errors in
            // the toolpath of the kinds only a start G-code prevents (the toolpath relies on
            // it to home, heat and wait; the writer sets the modes itself).
            const GcodeSpan start = preset_span(r.gcode.text, JERK_LINE_COMMENT, TOOLPATH_BEGIN);
            const GcodeSpan end = preset_span(r.gcode.text, TOOLPATH_END, "");
            std::string first, in_preset, unprepared;
            bool ours = false; // an error neither in nor caused by the preset's G-code
            for (const auto& diag : lr.diagnostics) {
                if (diag.severity != Severity::Error)
                    continue;
                const bool in_start = start.contains(diag.line), in_end = end.contains(diag.line);
                const std::string what = diag.rule + " " + diag.message;
                if (first.empty())
                    first = "line " + std::to_string(diag.line) + ": " + what;
                if (in_start || in_end) {
                    if (in_preset.empty())
                        in_preset = std::string(in_start ? "start_gcode" : "end_gcode") + " line " +
                                    std::to_string(diag.line - (in_start ? start : end).first + 1) +
                                    " (G-code line " + std::to_string(diag.line) +
                                    ") fails pdwcam's lint: " + what;
                } else if (diag.rule == rule_info(Rule::ColdExtrusion).id ||
                           diag.rule == rule_info(Rule::MotionBeforeHoming).id) {
                    if (unprepared.empty())
                        unprepared = "G-code line " + std::to_string(diag.line) + ": " + what;
                } else {
                    ours = true;
                }
            }
            const std::string preset = "printer preset \"" + r.presets.printer.name + "\"";
            const std::string count =
                std::to_string(lr.errors) + (lr.errors == 1 ? " error" : " errors");
            if (!in_preset.empty())
                throw InputError(preset, "",
                                 "its " + in_preset + " (" + count +
                                     "): correct its start or end G-code");
            if (!ours)
                throw InputError(preset, "",
                                 "its start G-code leaves the printer unprepared for the "
                                 "toolpath (" +
                                     unprepared + "; " + count +
                                     "): a start G-code must home (G28) and heat the nozzle "
                                     "and wait for it (M109)");
            std::string rules;
            for (const auto& [rule, n] : lr.count_by_rule)
                rules += (rules.empty() ? "" : ", ") + rule + " x" + std::to_string(n);
            throw std::logic_error("the G-code planned for " + d.file +
                                   " fails pdwcam's own lint (" + std::to_string(lr.errors) +
                                   " errors: " + rules + "; " + first + ")");
        }
    }
    return r;
}

} // namespace pdw::gcode

#include "gcode/compile.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "gcode/lint.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace pdw::gcode {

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
        // figures): any error is a bug of ours (exit 3), never a file on disk.
        const LintReport& lr = r.gcode.lint;
        if (lr.errors > 0) {
            std::string first;
            for (const auto& diag : lr.diagnostics)
                if (diag.severity == Severity::Error) {
                    first =
                        "line " + std::to_string(diag.line) + ": " + diag.rule + " " + diag.message;
                    break;
                }
            throw std::logic_error("the G-code planned for " + d.file +
                                   " fails pdwcam's own lint (" + std::to_string(lr.errors) +
                                   " errors; " + first + ")");
        }
    }
    return r;
}

} // namespace pdw::gcode

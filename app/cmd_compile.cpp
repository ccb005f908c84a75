// `pdwcam design.json -o part.gcode` and `pdwcam compile`: the main job.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/json_output.hpp"
#include "core/output.hpp"
#include "core/text.hpp"
#include "gcode/estimate.hpp"
#include "gcode/toolpath.hpp"
#include "job/job.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <optional>

namespace pdw::app {

namespace {

/// `--json` of the main job (kind "compile"): what was written, for scripts and notebooks.
std::string compile_json(const design::Design& d, const std::string& out,
                         const gcode::CompileResult& r, const sim::ValidationReport* v) {
    nlohmann::ordered_json j;
    j["pdwcam_output"] = {{"kind", "compile"}, {"version", OUTPUT_VERSION}};
    j["design"] = {{"name", d.name}, {"file", d.file}};
    j["output"] = out;
    j["printer"] = r.presets.printer.name;
    j["material"] = r.presets.material.name;
    j["process"] = r.presets.process.name;
    const std::size_t channels = r.toolpath.channels.size();
    j["strands"] = r.graph.strands.size();
    j["crossings"] = {{"total", r.graph.crossings.size()},
                      {"fused", r.graph.crossings.size() - channels},
                      {"sliding", channels}};
    j["channels"] = gcode::channel_summary(r.toolpath, r.presets.process);
    j["print_time_s"] = r.gcode.motion_time_s;
    j["filament_mm"] = r.gcode.filament_mm;
    j["filament_g"] = r.gcode.filament_g;
    j["lint"] = {{"errors", r.gcode.lint.errors}, {"warnings", r.gcode.lint.warnings}};
    if (v)
        j["validation"] = {{"stiffness", v->stiffness}, {"warnings", v->warnings}};
    else
        j["validation"] = nullptr;
    scrub_negative_zero(j);
    return j.dump(2) + "\n";
}

} // namespace

int run_compile(const std::string& design_path, std::string out, bool quiet, bool validate,
                const design::PresetChoice& presets, const std::string& json,
                const std::string& report) {
    if (out.empty())
        out = default_output(design_path, ".gcode");
    design::Design d = design::load_design(design_path, presets);
    gcode::CompileResult r = job::compile(d);
    std::optional<sim::ValidationReport> v;
    if (validate) { // the check by simulation comes before the file is written
        v = job::validate(d, r.graph);
        if (!quiet) { // -q: nothing on success, warnings included
            std::printf("%s\n", v->stiffness.c_str());
            for (const auto& w : v->warnings)
                std::fprintf(stderr, "pdwcam: warning: %s: %s\n", design_path.c_str(), w.c_str());
        }
    }
    // The report is made before anything is written, so a failure leaves no file behind.
    ReportOutcome outcome;
    const std::string html =
        report.empty() ? std::string() : render_report(d, r, out, ReportOptions{}, outcome);
    write_file_atomically(out, r.gcode.text);
    if (!report.empty()) {
        write_file_atomically(report, html);
        for (const auto& f : outcome.failures)
            std::fprintf(stderr, "pdwcam: warning: report: %s (shown in the report)\n", f.c_str());
    }
    if (!json.empty())
        write_file_atomically(json, compile_json(d, out, r, v ? &*v : nullptr));
    if (!quiet) {
        std::printf("%s: %zu strands, %zu crossings (%d fused, %d sliding), %zu channels\n",
                    out.c_str(), r.graph.strands.size(), r.graph.crossings.size(),
                    static_cast<int>(r.graph.crossings.size() - r.toolpath.channels.size()),
                    static_cast<int>(r.toolpath.channels.size()), r.toolpath.channels.size());
        if (const std::string ch = gcode::channel_summary(r.toolpath, r.presets.process);
            !ch.empty())
            std::printf("  %s\n", ch.c_str());
        std::printf("  estimated motion time %s, filament %s mm (%s g), printer %s, %s\n",
                    gcode::format_duration(r.gcode.motion_time_s).c_str(),
                    format_fixed(r.gcode.filament_mm, 1).c_str(),
                    format_fixed(r.gcode.filament_g, 2).c_str(), r.presets.printer.name.c_str(),
                    r.presets.material.name.c_str());
    }
    return 0;
}

Command add_compile(CLI::App& app) {
    struct Args {
        std::string design, out;
        bool quiet = false, no_validate = false;
        std::string json, report;
        design::PresetChoice presets;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand("compile", "Compile a design into G-code (the default)");
    sub->add_option("design", a->design, "Design file (JSON)")->required();
    sub->add_option("-o,--output", a->out, "Output G-code file (default: <design>.gcode)");
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
    sub->add_flag("--no-validate", a->no_validate, "Skip the check by simulation");
    sub->add_option("--json", a->json,
                    "Also write what was compiled as JSON (counts, channels, time, filament, "
                    "lint, the check)");
    sub->add_option("--report", a->report,
                    "Also write the HTML report of what was compiled (as `pdwcam report`)");
    add_preset_options(sub, a->presets);
    return {sub, [a] {
                return run_compile(a->design, a->out, a->quiet, !a->no_validate, a->presets,
                                   a->json, a->report);
            }};
}

} // namespace pdw::app

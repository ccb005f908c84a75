// `pdwcam design.json -o part.gcode` and `pdwcam compile`: the main job.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/text.hpp"
#include "gcode/estimate.hpp"
#include "gcode/toolpath.hpp"
#include "job/job.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

namespace pdw::app {

int run_compile(const std::string& design_path, std::string out, bool quiet, bool validate,
                const design::PresetChoice& presets) {
    if (out.empty())
        out = default_output(design_path, ".gcode");
    design::Design d = design::load_design(design_path, presets);
    gcode::CompileResult r = job::compile(d);
    if (validate) { // the check by simulation comes before the file is written
        sim::ValidationReport v = job::validate(d, r.graph);
        if (!quiet) { // -q: nothing on success, warnings included
            std::printf("%s\n", v.stiffness.c_str());
            for (const auto& w : v.warnings)
                std::fprintf(stderr, "pdwcam: warning: %s: %s\n", design_path.c_str(), w.c_str());
        }
    }
    write_file_atomically(out, r.gcode.text);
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
        design::PresetChoice presets;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand("compile", "Compile a design into G-code (the default)");
    sub->add_option("design", a->design, "Design file (JSON)")->required();
    sub->add_option("-o,--output", a->out, "Output G-code file (default: <design>.gcode)");
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
    sub->add_flag("--no-validate", a->no_validate, "Skip the check by simulation");
    add_preset_options(sub, a->presets);
    return {sub,
            [a] { return run_compile(a->design, a->out, a->quiet, !a->no_validate, a->presets); }};
}

} // namespace pdw::app

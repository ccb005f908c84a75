// `pdwcam show`: the strand graph (or the planned toolpath) as SVG.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "gcode/toolpath_svg.hpp"
#include "job/job.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

namespace pdw::app {

namespace {

int run_show(const std::string& design_path, std::string out, bool toolpath,
             const std::string& json, const design::PresetChoice& presets) {
    if (out.empty())
        out = default_output(design_path, toolpath ? ".toolpath.svg" : ".svg");
    design::Design d = design::load_design(design_path, presets);
    std::string svg;
    if (toolpath) {
        gcode::CompileResult r = job::compile(d);
        svg = gcode::render_toolpath_svg(r.toolpath, r.presets.printer, d.name);
    } else {
        design::StrandGraph g = job::strand_graph(d);
        svg = design::render_graph_svg(g, d.name);
        if (!json.empty())
            write_file_atomically(json, design::graph_json(g, d.name));
        std::printf("%s: %zu strands, %zu crossings\n", out.c_str(), g.strands.size(),
                    g.crossings.size());
    }
    write_file_atomically(out, svg);
    return 0;
}

} // namespace

Command add_show(CLI::App& app) {
    struct Args {
        std::string design, out;
        bool toolpath = false;
        std::string json;
        design::PresetChoice presets;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand("show", "Draw the strands and numbered crossings as SVG");
    sub->add_option("design", a->design, "Design file (JSON)")->required();
    sub->add_option("-o,--output", a->out, "Output SVG file (default: <design>.svg)");
    sub->add_flag("--toolpath", a->toolpath,
                  "Draw the planned toolpath instead (bottom strands, lifted strands, channels, "
                  "travel)");
    sub->add_option("--json", a->json,
                    "Also write the strands and numbered crossings as JSON (id, position, "
                    "strands, type, slider, rule, and the override that flips each)");
    add_preset_options(sub, a->presets);
    return {sub, [a] {
                if (a->toolpath && !a->json.empty())
                    throw InputError("--json", "",
                                     "show --json writes the crossings table: use it without "
                                     "--toolpath");
                return run_show(a->design, a->out, a->toolpath, a->json, a->presets);
            }};
}

} // namespace pdw::app

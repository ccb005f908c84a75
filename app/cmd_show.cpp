// `pdwcam show`: the strand graph (or the planned toolpath) as SVG.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "gcode/lint.hpp"
#include "gcode/toolpath_svg.hpp"
#include "job/job.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace pdw::app {

namespace {

bool is_gcode_file(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".bgcode")
        throw InputError(path, "",
                         "binary G-code (.bgcode) is not supported: export plain G-code (.gcode)");
    return ext == ".gcode" || ext == ".gco" || ext == ".g";
}

/// `show part.gcode`: any G-code file (a batch plate, a slicer's) drawn by role as lint reads it.
int run_show_gcode(const std::string& path, std::string out, const design::PresetChoice& presets,
                   bool quiet) {
    if (out.empty())
        out = default_output(path, ".toolpath.svg");
    std::string head(std::size_t{1} << 16, '\0');
    {
        std::ifstream in(path, std::ios::binary);
        in.read(head.data(), static_cast<std::streamsize>(head.size()));
        head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
    }
    gcode::LintOptions opt;
    choose_gcode_presets(head, presets.printer, presets.material, quiet, "show", opt);
    gcode::LintReport lint;
    const gcode::DrawnPath p = gcode::read_drawn_path(path, opt, &lint);
    const std::string title = std::filesystem::path(path).filename().string();
    write_file_atomically(out, gcode::render_toolpath_svg(p, opt.printer, title));
    if (!quiet) {
        std::size_t extruding = 0;
        for (const auto& s : p.segments)
            extruding += s.extruding;
        std::printf("%s: %zu moves (%zu extruding) in %zu roles; lint: %llu errors, %llu "
                    "warnings (pdwcam lint %s)\n",
                    out.c_str(), p.segments.size(), extruding, p.roles.size(),
                    static_cast<unsigned long long>(lint.errors),
                    static_cast<unsigned long long>(lint.warnings), path.c_str());
    }
    return 0;
}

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
        bool toolpath = false, quiet = false;
        std::string json;
        design::PresetChoice presets;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand(
        "show", "Draw the strands and numbered crossings as SVG (or a G-code file's toolpath)");
    sub->add_option("design", a->design,
                    "Design file (JSON), or a G-code file (.gcode, .gco, .g: a batch plate, a "
                    "slicer's output) to draw by role")
        ->required();
    sub->add_option("-o,--output", a->out, "Output SVG file (default: <design>.svg)");
    sub->add_flag("--toolpath", a->toolpath,
                  "Draw the planned toolpath instead (bottom strands, lifted strands, channels, "
                  "travel)");
    sub->add_option("--json", a->json,
                    "Also write the strands and numbered crossings as JSON (id, position, "
                    "strands, type, slider, rule, and the override that flips each)");
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success (a G-code file)");
    add_preset_options(sub, a->presets);
    return {sub, [a] {
                if (is_gcode_file(a->design)) {
                    if (!a->json.empty())
                        throw InputError("--json", "",
                                         "show --json writes a design's crossings table: a "
                                         "G-code file has none");
                    if (!a->presets.process.empty())
                        throw InputError("--process", "",
                                         "a G-code file is drawn as it is: --process does not "
                                         "apply (--printer chooses the bed)");
                    return run_show_gcode(a->design, a->out, a->presets, a->quiet);
                }
                if (a->toolpath && !a->json.empty())
                    throw InputError("--json", "",
                                     "show --json writes the crossings table: use it without "
                                     "--toolpath");
                return run_show(a->design, a->out, a->toolpath, a->json, a->presets);
            }};
}

} // namespace pdw::app

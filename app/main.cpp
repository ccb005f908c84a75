// pdwcam command line: parses arguments, calls the libraries, prints, maps errors to exit codes.
// Exit codes: 0 success, 1 a failed check, 2 bad input or unreadable/unwritable files, 3 internal.
#include "batch/batch.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "design/design.hpp"
#include "design/strand_graph.hpp"
#include "gcode/compile.hpp"
#include "gcode/estimate.hpp"
#include "gcode/lint.hpp"
#include "gcode/toolpath_svg.hpp"
#include "sim/report.hpp"
#include "sim/simulate.hpp"
#include "sim/validate.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <unistd.h>

namespace {

using namespace pdw;

std::string default_output(const std::string& design_path, const std::string& ext) {
    if (design_path == "-")
        return "-"; // a design from standard input: its output to standard output
    return std::filesystem::path(design_path).stem().string() + ext;
}

// Every option given on the command line with an empty value ("-o ''") is an error, never a
// silent default; an output option set to "-" sends the data to standard output and every
// message to standard error.
void check_option_values(const CLI::App& app) {
    for (const CLI::App* sub : app.get_subcommands()) // the one given, if any
        check_option_values(*sub);
    for (const CLI::Option* opt : app.get_options()) {
        if (opt->count() == 0 || opt->get_type_size() == 0)
            continue;
        for (const auto& v : opt->results()) {
            if (v.empty())
                throw pdw::IoError("option " + opt->get_name() +
                                   " has an empty value (give a file name, or - for standard "
                                   "output)");
            const std::string name = opt->get_name();
            if (v == "-" && (name == "-o,--output" || name == "--json" || name == "--svg" ||
                             name == "--vtp" || name == "--output" || name == "-o"))
                pdw::reserve_stdout_for_data();
        }
    }
}

// The printed strand as the simulator's rod cross-section: one strand graph, one set of process
// values for both the G-code and the mechanics.
sim::Section section_of(const gcode::PresetSet& ps) {
    return sim::section_from(ps.material.youngs_modulus_mpa, ps.material.poisson_ratio,
                             ps.process.strand_width_mm, ps.process.strand_height_mm);
}

int run_compile(const std::string& design_path, std::string out, bool quiet, bool validate) {
    if (out.empty())
        out = default_output(design_path, ".gcode");
    design::Design d = design::load_design(design_path);
    gcode::CompileResult r = gcode::compile_design(d);
    if (validate) { // the check by simulation comes before the file is written
        sim::ValidationReport v = sim::validate_design(d, r.graph, section_of(r.presets),
                                                       r.presets.process.strand_width_mm);
        if (!quiet)
            std::printf("%s\n", v.stiffness.c_str());
        if (!quiet) // -q: nothing on success, warnings included
            for (const auto& w : v.warnings)
                std::fprintf(stderr, "pdwcam: warning: %s: %s\n", design_path.c_str(), w.c_str());
    }
    write_file_atomically(out, r.gcode.text);
    if (!quiet) {
        std::printf("%s: %zu strands, %zu crossings (%d fused, %d sliding), %zu channels\n",
                    out.c_str(), r.graph.strands.size(), r.graph.crossings.size(),
                    static_cast<int>(r.graph.crossings.size() - r.toolpath.channels.size()),
                    static_cast<int>(r.toolpath.channels.size()), r.toolpath.channels.size());
        std::printf("  estimated motion time %s, filament %s mm (%s g), printer %s, %s\n",
                    gcode::format_duration(r.gcode.motion_time_s).c_str(),
                    format_fixed(r.gcode.filament_mm, 1).c_str(),
                    format_fixed(r.gcode.filament_g, 2).c_str(), r.presets.printer.name.c_str(),
                    r.presets.material.name.c_str());
    }
    return 0;
}

// Writes each (path, content) whose path is not empty, atomically, and says so.
void write_outputs(const std::vector<std::pair<std::string, std::function<std::string()>>>& files,
                   bool quiet) {
    for (const auto& [path, content] : files)
        if (!path.empty())
            write_file_atomically(path, content());
    if (!quiet)
        for (const auto& f : files)
            if (!f.first.empty())
                std::printf("  wrote %s\n", f.first.c_str());
}

// `preview` and `simulate` predict designs the fabrication planner refuses (the paper's sliding
// circles at r = 8 mm, 10 % overlap, say), so they can be compared; they say so.
void warn_if_unprintable(const design::Design& d, const std::string& path, bool quiet) {
    if (quiet)
        return;
    try {
        (void)gcode::compile_design(d, false);
    } catch (const pdw::InputError& e) {
        std::string why = e.what();
        const std::string prefix = path + ": ";
        if (why.rfind(prefix, 0) == 0)
            why = why.substr(prefix.size());
        std::fprintf(stderr,
                     "pdwcam: warning: %s: predicted, but the G-code for it would be refused: "
                     "%s\n",
                     path.c_str(), why.c_str());
    } catch (const std::exception&) {
        // Not the place to report compile problems of other kinds.
    }
}

struct SimulateArgs {
    std::string design, json, svg, vtp, model;
    int steps = 0;
    int max_iterations = 300;
    double sliding_gap = 0;
    double time_limit = 0;
    bool quiet = false;
};

int run_simulate(const SimulateArgs& a) {
    design::Design d = design::load_design(a.design);
    if (!d.simulation)
        throw InputError(a.design, "/simulation",
                         "no \"simulation\" block: give boundary conditions and loads "
                         "(\"fix\", \"displace\", \"forces\", \"axial_forces\"; see "
                         "docs/simulation.md)");
    design::SimulationSpec spec = *d.simulation;
    if (!a.model.empty())
        spec.model = a.model == "planar" ? design::SimModel::Planar
                     : a.model == "3d"   ? design::SimModel::Full3D
                                         : design::SimModel::Auto;
    if (a.steps > 0)
        spec.steps = a.steps;
    gcode::PresetSet ps = gcode::resolve_presets(d);
    design::StrandGraph g = design::build_strand_graph(d, gcode::graph_options(ps.process));
    sim::SimulationOptions so;
    so.file = a.design;
    so.model.sliding_gap_mm = a.sliding_gap > 0 ? a.sliding_gap : ps.process.strand_width_mm;
    so.newton.max_iterations = a.max_iterations;
    so.time_budget_s = a.time_limit;
    // A progress line on a terminal once the run has taken more than a second.
    const auto start = std::chrono::steady_clock::now();
    bool shown = false;
    if (!a.quiet && isatty(fileno(stderr)))
        so.progress = [&](double load, long iterations) {
            double el =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            if (el < 1)
                return;
            shown = true;
            std::fprintf(stderr, "\r  load %5.1f %%, %ld Newton iterations, %.0f s   ", 100 * load,
                         iterations, el);
        };
    sim::SimulationResult r = sim::simulate(g, spec, section_of(ps), so);
    if (shown)
        std::fprintf(stderr, "\n");
    warn_if_unprintable(d, a.design, a.quiet);
    if (!a.quiet || !r.converged)
        std::printf("%s: %s", d.name.c_str(), sim::simulation_summary(r).c_str());
    if (!r.converged) {
        std::fprintf(stderr, "pdwcam: simulation did not converge: %s (no files written)\n",
                     r.reason.c_str());
        return 1;
    }
    std::string svg = a.svg.empty() && a.json.empty() && a.vtp.empty()
                          ? default_output(a.design, ".sim.svg")
                          : a.svg;
    write_outputs({{a.json, [&] { return sim::simulation_json(r, d.name); }},
                   {svg, [&] { return sim::simulation_svg(r, d.name + " - simulation"); }},
                   {a.vtp, [&] { return sim::simulation_vtp(r); }}},
                  a.quiet);
    return 0;
}

struct PreviewArgs {
    std::string design, json, svg, model = "auto";
    double strain = 0;
    double sliding_gap = 0;
    double time_limit = 0;
    int directions = 200;
    int tiles = 1;
    bool quiet = false;
};

int run_preview(const PreviewArgs& a) {
    design::Design d = design::load_design(a.design);
    gcode::PresetSet ps = gcode::resolve_presets(d);
    sim::HomogenizationOptions ho;
    ho.strain = a.strain;
    ho.directions = a.directions;
    ho.tiles = a.tiles;
    ho.model_kind = a.model == "planar" ? design::SimModel::Planar
                    : a.model == "3d"   ? design::SimModel::Full3D
                                        : design::SimModel::Auto;
    ho.time_budget_s = a.time_limit;
    ho.model.sliding_gap_mm = a.sliding_gap > 0 ? a.sliding_gap : ps.process.strand_width_mm;
    bool bar = a.strain != 0 && !a.quiet && isatty(fileno(stderr));
    if (bar)
        ho.progress = [](int done, int total) {
            int w = 40, f = w * done / total;
            std::fprintf(stderr, "\r  [%s%s] %d/%d directions", std::string(f, '#').c_str(),
                         std::string(w - f, ' ').c_str(), done, total);
            if (done == total)
                std::fprintf(stderr, "\n");
        };
    sim::HomogenizationResult r = sim::homogenize(d, section_of(ps), ho);
    warn_if_unprintable(d, a.design, a.quiet);
    if (!a.quiet || !r.converged)
        std::printf("%s: %s", d.name.c_str(), sim::homogenization_summary(r).c_str());
    if (!r.converged) {
        std::fprintf(stderr, "pdwcam: preview: %s (no files written)\n", r.reason.c_str());
        return 1;
    }
    std::string svg =
        a.svg.empty() && a.json.empty() ? default_output(a.design, ".preview.svg") : a.svg;
    write_outputs(
        {{a.json, [&] { return sim::homogenization_json(r, d.name); }},
         {svg, [&] { return sim::homogenization_svg(r, d.name + " - predicted stiffness"); }}},
        a.quiet);
    return 0;
}

int run_show(const std::string& design_path, std::string out, bool toolpath) {
    if (out.empty())
        out = default_output(design_path, toolpath ? ".toolpath.svg" : ".svg");
    design::Design d = design::load_design(design_path);
    std::string svg;
    if (toolpath) {
        gcode::CompileResult r = gcode::compile_design(d);
        svg = gcode::render_toolpath_svg(r.toolpath, r.presets.printer, d.name);
    } else {
        gcode::PresetSet ps = gcode::resolve_presets(d);
        design::StrandGraph g = design::build_strand_graph(d, gcode::graph_options(ps.process));
        svg = design::render_graph_svg(g, d.name);
        std::printf("%s: %zu strands, %zu crossings\n", out.c_str(), g.strands.size(),
                    g.crossings.size());
    }
    write_file_atomically(out, svg);
    return 0;
}

struct LintArgs {
    std::string file, printer = "prusa-mk3s", material = "pla", json;
    std::vector<std::string> ignore;
    int max_warnings = -1;
    std::size_t max_shown = 20;
    bool quiet = false;
};

int run_lint(const LintArgs& a) {
    gcode::LintOptions opt;
    opt.printer = gcode::PresetLibrary::printer_by_name_or_file(a.printer);
    opt.material = gcode::PresetLibrary::material_by_name_or_file(a.material);
    for (const auto& r : a.ignore) {
        bool known = false;
        for (const auto& info : gcode::lint_rules())
            known = known || r == info.id || r == info.name;
        if (!known)
            throw InputError("--ignore", "",
                             "unknown rule \"" + r + "\" (`pdwcam lint --rules` lists them)");
        for (const auto& info : gcode::lint_rules())
            if (r == info.id || r == info.name)
                opt.ignore.insert(info.id);
    }
    gcode::LintReport rep = gcode::lint_file(a.file, opt);
    std::string text = gcode::format_lint_text(rep, a.file, a.max_shown);
    if (!a.json.empty())
        write_file_atomically(a.json, gcode::format_lint_json(rep, a.file));
    if (!a.quiet || rep.errors > 0)
        std::fputs(text.c_str(), stdout);
    if (rep.errors > 0)
        return 1;
    if (a.max_warnings >= 0 && rep.warnings > static_cast<std::uint64_t>(a.max_warnings)) {
        std::printf("%s: %llu warnings exceed --max-warnings %d\n", a.file.c_str(),
                    static_cast<unsigned long long>(rep.warnings), a.max_warnings);
        return 1;
    }
    return 0;
}

struct BatchArgs {
    std::string sweep, out, shard = "1/1", order = "sequential";
    int jobs = 1;
    bool plates = false, plates_only = false, preview = false, quiet = false;
};

int run_batch(const BatchArgs& a) {
    batch::BatchOptions o;
    o.out_dir = a.out.empty() ? "prints" : a.out;
    o.jobs = std::max(1, a.jobs);
    int i = 0, n = 0;
    char slash = 0;
    if (std::sscanf(a.shard.c_str(), "%d%c%d", &i, &slash, &n) != 3 || slash != '/' || n < 1 ||
        i < 1 || i > n)
        throw InputError("--shard", "", "expected i/N with 1 <= i <= N, got \"" + a.shard + "\"");
    o.shard_index = i - 1;
    o.shard_count = n;
    o.plates = a.plates || a.plates_only;
    o.preview = a.preview;
    o.variant_files = !a.plates_only;
    o.order = a.order == "together" ? batch::PlateOrder::Together : batch::PlateOrder::Sequential;
    batch::Sweep sweep = batch::load_sweep(a.sweep);
    batch::BatchResult r = batch::run_batch(sweep, o, [&](const std::string& line) {
        if (!a.quiet)
            std::printf("%s\n", line.c_str());
    });
    write_file_atomically(o.out_dir + "/manifest.json", batch::manifest_json(r));
    write_file_atomically(o.out_dir + "/manifest.csv", batch::manifest_csv(r));
    std::printf("%s: %zu variants (%zu failed), %zu plates; manifest in %s/manifest.{json,csv}\n",
                sweep.name.c_str(), r.variants.size(), r.failed(), r.plates.size(),
                o.out_dir.c_str());
    return r.failed() > 0 ? 2 : 0;
}

int run_merge(const std::vector<std::string>& files, const std::string& out) {
    batch::BatchResult r = batch::merge_manifests(files);
    std::string dir = out.empty() ? "." : out;
    std::filesystem::create_directories(dir);
    write_file_atomically(dir + "/manifest.json", batch::manifest_json(r));
    write_file_atomically(dir + "/manifest.csv", batch::manifest_csv(r));
    std::printf("%s: %zu variants from %zu manifests -> %s/manifest.{json,csv}\n",
                r.sweep_name.c_str(), r.variants.size(), files.size(), dir.c_str());
    return r.failed() > 0 ? 2 : 0;
}

int run_rules() {
    for (const auto& r : gcode::lint_rules())
        std::printf("%s  %-8s %-28s %s\n", r.id,
                    r.severity == gcode::Severity::Error ? "error" : "warning", r.name,
                    r.description);
    return 0;
}

int run_presets(const std::string& show) {
    if (!show.empty()) {
        std::string text = gcode::PresetLibrary::embedded_text(show);
        if (text.empty())
            throw InputError("--show", "",
                             "no embedded preset named \"" + show +
                                 "\" (`pdwcam presets` lists them)");
        std::fputs(text.c_str(), stdout);
        return 0;
    }
    std::printf("%-10s %-14s %s\n", "KIND", "NAME", "DESCRIPTION");
    for (const auto& p : gcode::PresetLibrary::list())
        std::printf("%-10s %-14s %s\n", p.kind.c_str(), p.name.c_str(), p.description.c_str());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"pdwcam " PDWCAM_VERSION
                 " - compile Programmable Digital Weave designs into G-code.\n\n"
                 "  pdwcam design.json -o part.gcode      compile a design (the main job)\n"
                 "  pdwcam show design.json -o d.svg      draw strands and numbered crossings\n"
                 "  pdwcam preview design.json            predicted stiffness E(theta), nu(theta)\n"
                 "  pdwcam simulate design.json           equilibrium under the design's loads\n"
                 "  pdwcam presets                        list the embedded presets\n"
                 "  pdwcam lint part.gcode                check G-code against a printer\n"
                 "  pdwcam batch sweep.json -o prints/    many variants, plates, manifest\n\n"
                 "Exit codes: 0 ok, 1 failed check, 2 bad input, 3 internal error.",
                 "pdwcam"};
    app.set_version_flag("--version", std::string("pdwcam ") + PDWCAM_VERSION);
    app.require_subcommand(0, 1);

    std::string design_path, out;
    bool quiet = false;
    app.add_option("design", design_path, "Design file (JSON) to compile")->type_name("DESIGN");
    app.add_option("-o,--output", out, "Output G-code file (default: <design>.gcode)")
        ->type_name("FILE");
    app.add_flag("-q,--quiet", quiet, "Print nothing on success");
    bool no_validate = false;
    app.add_flag("--no-validate", no_validate,
                 "Skip the check by simulation before compiling (connectivity, sliding travel, "
                 "stiffness summary, mechanisms)");

    auto* compile = app.add_subcommand("compile", "Compile a design into G-code (the default)");
    std::string c_design, c_out;
    compile->add_option("design", c_design, "Design file (JSON)")->required();
    compile->add_option("-o,--output", c_out, "Output G-code file (default: <design>.gcode)");
    compile->add_flag("-q,--quiet", quiet, "Print nothing on success");
    compile->add_flag("--no-validate", no_validate, "Skip the check by simulation");

    auto* show = app.add_subcommand("show", "Draw the strands and numbered crossings as SVG");
    std::string s_design, s_out;
    bool s_toolpath = false;
    show->add_option("design", s_design, "Design file (JSON)")->required();
    show->add_option("-o,--output", s_out, "Output SVG file (default: <design>.svg)");
    show->add_flag("--toolpath", s_toolpath,
                   "Draw the planned toolpath instead (bottom strands, lifted strands, channels, "
                   "travel)");

    auto* simulate_cmd = app.add_subcommand(
        "simulate", "Solve the design's \"simulation\" block (boundary conditions, loads) to "
                    "equilibrium and draw the deformed weave");
    SimulateArgs sa;
    simulate_cmd->add_option("design", sa.design, "Design file (JSON) with a simulation block")
        ->required();
    simulate_cmd->add_option("--json", sa.json,
                             "Write positions, sliding, reactions, energies, iterations (JSON)");
    simulate_cmd->add_option("--svg", sa.svg,
                             "Write top and side views, rest vs deformed (default "
                             "<design>.sim.svg when no other output is given)");
    simulate_cmd->add_option("--vtp", sa.vtp, "Write VTK PolyData for ParaView");
    simulate_cmd->add_option("--model", sa.model, "auto (default), planar or 3d")
        ->check(CLI::IsMember({"auto", "planar", "3d"}));
    simulate_cmd->add_option("--steps", sa.steps, "Load steps (overrides the design's)")
        ->check(CLI::Range(1, 10000));
    simulate_cmd
        ->add_option("--sliding-gap", sa.sliding_gap,
                     "Closest a channel comes to a fixed feature on its slider, mm (default: the "
                     "strand width)")
        ->check(CLI::Range(0.01, 20.0));
    simulate_cmd
        ->add_option("--max-iterations", sa.max_iterations,
                     "Newton iterations per load step before giving up (default 300)")
        ->check(CLI::Range(1, 100000));
    simulate_cmd
        ->add_option("--time-limit", sa.time_limit,
                     "Stop (exit 1, nothing written) after this many seconds (default: none; the "
                     "number of Newton iterations over all steps is bounded anyway)")
        ->check(CLI::Range(0.0, 1e6));
    simulate_cmd->add_flag("-q,--quiet", sa.quiet, "Print nothing on success");

    auto* preview_cmd = app.add_subcommand(
        "preview", "Predict the sheet's stiffness before printing: homogenise the periodic unit "
                   "cell, E(theta) and nu(theta) as a polar plot");
    PreviewArgs pa;
    preview_cmd->add_option("design", pa.design, "Design file (JSON) with one periodic pattern")
        ->required();
    preview_cmd
        ->add_option("--strain", pa.strain,
                     "Applied uniaxial strain, e.g. 0.1 or 0.3 (default 0: small strain, the "
                     "tangent)")
        ->check(CLI::Range(-0.5, 1.0));
    preview_cmd->add_option("--directions", pa.directions, "Directions over [0, 180) (default 200)")
        ->check(CLI::Range(1, 3600));
    preview_cmd
        ->add_option("--tiles", pa.tiles,
                     "Cells per side of the periodic domain (default 1: the unit cell; at most "
                     "16, 256 cells)")
        ->check(CLI::Range(1, 16));
    preview_cmd
        ->add_option("--sliding-gap", pa.sliding_gap,
                     "Closest a channel comes to a fused crossing, channel, corner or strand end "
                     "on its slider, mm (default: the strand width)")
        ->check(CLI::Range(0.01, 20.0));
    preview_cmd
        ->add_option("--model", pa.model,
                     "Finite strain: auto (default: planar, checked in 3D on the cell and on 2 x 2 "
                     "and 4 x 4 cells, 3D where unstable), planar, or 3d")
        ->check(CLI::IsMember({"auto", "planar", "3d"}));
    preview_cmd
        ->add_option("--time-limit", pa.time_limit,
                     "Stop after this many seconds (exit 1, nothing written; the Newton "
                     "iterations over the sweep are bounded anyway)")
        ->check(CLI::Range(0.0, 1e6));
    preview_cmd->add_option("--json", pa.json, "Write the unit cell and samples as JSON");
    preview_cmd->add_option("--svg", pa.svg,
                            "Write polar plots of E and nu (default <design>.preview.svg when "
                            "no other output is given)");
    preview_cmd->add_flag("-q,--quiet", pa.quiet, "Print nothing on success");

    auto* presets = app.add_subcommand("presets", "List the embedded printer, material and "
                                                  "process presets");
    std::string p_show;
    presets->add_option("--show", p_show,
                        "Print the JSON of one embedded preset (a start for "
                        "your own preset file)");

    auto* lint =
        app.add_subcommand("lint", "Check G-code against a printer preset and print statistics");
    LintArgs la;
    bool list_rules = false;
    lint->add_option("gcode", la.file, "G-code file to check");
    lint->add_option("--printer", la.printer,
                     "Printer preset: embedded name or .json file (default prusa-mk3s)");
    lint->add_option("--material", la.material, "Material preset for flow and mass (default pla)");
    lint->add_option("--ignore", la.ignore, "Do not report this rule (id or name); repeatable")
        ->take_all();
    lint->add_option("--max-warnings", la.max_warnings,
                     "Fail (exit 1) with more warnings than this");
    lint->add_option("--max-shown", la.max_shown,
                     "Messages shown per rule (default 20; --json has more)");
    lint->add_option("--json", la.json, "Also write the report as JSON to this file");
    lint->add_flag("-q,--quiet", la.quiet, "Print nothing when there are no errors");
    lint->add_flag("--rules", list_rules, "List the rules and exit");

    auto* batch_cmd =
        app.add_subcommand("batch", "Compile every variant of a sweep: G-code per variant, "
                                    "plates, and a manifest");
    BatchArgs ba;
    batch_cmd->add_option("sweep", ba.sweep, "Sweep file (JSON)")->required();
    batch_cmd->add_option("-o,--output", ba.out, "Output directory (default: prints)");
    batch_cmd->add_option("-j,--jobs", ba.jobs, "Variants compiled in parallel (default 1)");
    batch_cmd->add_option("--shard", ba.shard,
                          "Run shard i of N (i/N), e.g. $SLURM_ARRAY_TASK_ID/N");
    batch_cmd->add_flag("--plates", ba.plates,
                        "Also arrange the variants on plates (several per bed)");
    batch_cmd->add_flag("--plates-only", ba.plates_only, "Write plates but no per-variant files");
    batch_cmd
        ->add_option("--order", ba.order,
                     "Plate printing order: sequential (part after part) or "
                     "together (all bottom strands, then lifted, then channels)")
        ->check(CLI::IsMember({"sequential", "together"}));
    batch_cmd->add_flag("--preview", ba.preview, "Add the predicted stiffness to the manifest");
    batch_cmd->add_flag("-q,--quiet", ba.quiet, "Only the summary line");
    auto* merge_cmd = app.add_subcommand("batch-merge", "Merge the manifests of batch shards");
    std::vector<std::string> merge_files;
    std::string merge_out;
    merge_cmd->add_option("manifests", merge_files, "manifest.json files of the shards")
        ->required();
    merge_cmd->add_option("-o,--output", merge_out, "Directory for the merged manifest.{json,csv}");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }

    try {
        pdw::install_cleanup_on_signals();
        check_option_values(app);
        if (design_path == "-" && out.empty())
            pdw::reserve_stdout_for_data();
        if (*compile)
            return run_compile(c_design, c_out, quiet, !no_validate);
        if (*show)
            return run_show(s_design, s_out, s_toolpath);
        if (*presets)
            return run_presets(p_show);
        if (*simulate_cmd)
            return run_simulate(sa);
        if (*preview_cmd)
            return run_preview(pa);
        if (*batch_cmd)
            return run_batch(ba);
        if (*merge_cmd)
            return run_merge(merge_files, merge_out);
        if (*lint) {
            if (list_rules)
                return run_rules();
            if (la.file.empty()) {
                std::cerr << lint->help() << "\nerror: no G-code file given\n";
                return 2;
            }
            return run_lint(la);
        }
        if (design_path.empty()) {
            std::cerr << app.help() << "\nerror: no design file given\n";
            return 2;
        }
        return run_compile(design_path, out, quiet, !no_validate);
    } catch (const pdw::Error& e) {
        std::cerr << "pdwcam: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "pdwcam: internal error: " << e.what()
                  << "\n(please report this with the input that caused it)\n";
        return 3;
    }
}

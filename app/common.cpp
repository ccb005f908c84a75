// Helpers the subcommands share: default output names, option checks, writing outputs.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "gcode/compile.hpp"
#include "gcode/lint.hpp"
#include "job/job.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace pdw::app {

std::string default_output(const std::string& design_path, const std::string& ext) {
    if (design_path == "-")
        return "-"; // a design from standard input: its output to standard output
    return std::filesystem::path(design_path).stem().string() + ext;
}

void check_option_values(const CLI::App& app) {
    for (const CLI::App* sub : app.get_subcommands()) // the one given, if any
        check_option_values(*sub);
    for (const CLI::Option* opt : app.get_options()) {
        if (opt->count() == 0 || opt->get_type_size() == 0)
            continue;
        for (const auto& v : opt->results()) {
            if (v.empty())
                throw IoError("option " + opt->get_name() +
                              " has an empty value (give a file name, or - for standard output)");
            const std::string name = opt->get_name();
            if (v == "-" && (name == "-o,--output" || name == "--json" || name == "--svg" ||
                             name == "--vtp" || name == "--output" || name == "-o"))
                reserve_stdout_for_data();
        }
    }
}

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

void warn_if_unprintable(const design::Design& d, const std::string& path, bool quiet) {
    if (quiet)
        return;
    try {
        const gcode::CompileResult c = job::compile(d, false);
        const auto& drops = c.toolpath.slider_drops;
        if (!drops.empty()) {
            std::string where;
            for (std::size_t i = 0; i < std::min<std::size_t>(3, drops.size()); ++i)
                where += (i ? "; " : "") + drops[i].strand + " between crossings " +
                         std::to_string(drops[i].crossing_a) + " and " +
                         std::to_string(drops[i].crossing_b) + ": " + drops[i].reason;
            if (drops.size() > 3)
                where += "; and " + std::to_string(drops.size() - 3) + " more";
            std::fprintf(stderr,
                         "pdwcam: warning: %s: %zu place%s where a slider comes down to the bed "
                         "between two of its sliding crossings (%s): it is printed with a bump "
                         "there, which can catch when it slides, and simulated straight\n",
                         path.c_str(), drops.size(), drops.size() == 1 ? "" : "s", where.c_str());
        }
    } catch (const InputError& e) {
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

design::SimModel model_kind(const std::string& name) {
    return name == "planar" ? design::SimModel::Planar
           : name == "3d"   ? design::SimModel::Full3D
                            : design::SimModel::Auto;
}

void add_linear_solver_option(CLI::App* sub, sim::LinearSolverKind& kind) {
    sub->add_option_function<std::string>(
           "--linear-solver",
           [&kind](const std::string& name) { sim::parse_linear_solver(name, kind); },
           "The linear solver under Newton's method: cholmod (default: CHOLMOD's ordering; "
           "its simplicial factorisation, pdwcam's supernodal one on two threads from 1e7 "
           "flops), cholmod-simplicial (CHOLMOD's simplicial at every size), "
           "cholmod-supernodal, eigen-ldlt or cg (conjugate gradients with an incomplete "
           "Cholesky preconditioner; definiteness still checked directly); same results, "
           "different speed (docs/simulation.md, docs/speed-accuracy.md)")
        ->check(CLI::IsMember(
            {"cholmod", "cholmod-simplicial", "cholmod-supernodal", "eigen-ldlt", "cg"}))
        ->type_name("NAME");
}

void add_preset_options(CLI::App* sub, design::PresetChoice& choice) {
    sub->add_option("--printer", choice.printer,
                    "Printer preset instead of the design's: embedded name (`pdwcam presets`), "
                    ".json file or PrusaSlicer .ini")
        ->type_name("PRESET");
    sub->add_option("--material", choice.material,
                    "Material preset instead of the design's: name, .json or PrusaSlicer .ini")
        ->type_name("PRESET");
    sub->add_option("--process", choice.process,
                    "Process preset instead of the design's: name or .json file")
        ->type_name("PRESET");
}

namespace {
constexpr const char* DEFAULT_GCODE_PRINTER = "prusa-mk3s";
constexpr const char* DEFAULT_GCODE_MATERIAL = "pla";
} // namespace

void choose_gcode_presets(const std::string& head, const std::string& printer_option,
                          const std::string& material_option, bool quiet,
                          const std::string& command, gcode::LintOptions& opt) {
    const gcode::FileOrigin origin = gcode::read_file_origin(head);
    auto embedded = [](const std::string& kind, const std::string& name) {
        if (name.empty())
            return false;
        for (const auto& i : presets::PresetLibrary::list())
            if (i.kind == kind && i.name == name)
                return true;
        return false;
    };
    std::string printer = printer_option, why;
    if (printer.empty()) {
        if (origin.pdwcam && embedded("printer", origin.printer)) {
            printer = origin.printer;
            why = "named in the file's pdwcam header";
        } else if (std::string m = presets::PresetLibrary::printer_for_model(origin.model);
                   !m.empty()) {
            printer = m;
            why = "the file's printer check M862.3 P \"" + origin.model + "\"";
        } else {
            printer = DEFAULT_GCODE_PRINTER;
            why = origin.model.empty()
                      ? "the default: the file does not say which printer it is for"
                      : "the default: no preset is made for the file's printer \"" + origin.model +
                            "\"";
        }
    }
    std::string material = material_option;
    if (material.empty())
        material = origin.pdwcam && embedded("material", origin.material) ? origin.material
                                                                          : DEFAULT_GCODE_MATERIAL;
    opt.printer = presets::PresetLibrary::printer_by_name_or_file(printer);
    opt.material = presets::PresetLibrary::material_by_name_or_file(material);
    // A temperature its material preset chose on purpose, in a file pdwcam made with it.
    if (origin.pdwcam && origin.material == opt.material.name &&
        opt.material.nozzle_temp_deliberate)
        opt.deliberate_nozzle_temp_c = opt.material.nozzle_temp_c;
    if (!quiet && !why.empty())
        std::fprintf(stderr, "pdwcam %s: %s against %s (%s; --printer to choose)\n",
                     command.c_str(), command == "lint" ? "checking" : "drawing", printer.c_str(),
                     why.c_str());
}

} // namespace pdw::app

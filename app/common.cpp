// Helpers the subcommands share: default output names, option checks, writing outputs.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "job/job.hpp"

#include <CLI/CLI.hpp>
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
        (void)job::compile(d, false);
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

} // namespace pdw::app

// `pdwcam lint`: any G-code checked against a printer preset, with statistics.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "gcode/lint.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

namespace pdw::app {

namespace {

/// The origin of a file is read from its first bytes (pdwcam's header, the start G-code).
constexpr std::size_t ORIGIN_HEAD_BYTES = 1 << 16;

struct LintArgs {
    std::string file, printer, material, json, out;
    std::vector<std::string> ignore;
    int max_warnings = -1;
    std::size_t max_shown = 20;
    bool quiet = false, list_rules = false;
};

int run_rules() {
    for (const auto& r : gcode::lint_rules())
        std::printf("%s  %-8s %-28s %s\n", r.id,
                    r.severity == gcode::Severity::Error ? "error" : "warning", r.name,
                    r.description);
    return 0;
}

int run_lint(const LintArgs& a) {
    gcode::LintOptions opt;
    // The head of the file tells its printer; standard input is read whole to have it.
    std::string all, head;
    if (a.file == "-") {
        std::ostringstream ss;
        ss << std::cin.rdbuf();
        all = ss.str();
        head = all.substr(0, ORIGIN_HEAD_BYTES);
    } else {
        std::ifstream in(a.file, std::ios::binary);
        head.resize(ORIGIN_HEAD_BYTES);
        in.read(head.data(), static_cast<std::streamsize>(head.size()));
        head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
    }
    choose_gcode_presets(head, a.printer, a.material, a.quiet, "lint", opt);
    for (const auto& r : a.ignore) {
        const gcode::RuleInfo* info = gcode::find_rule(r);
        if (!info)
            throw InputError("--ignore", "",
                             "unknown rule \"" + r + "\" (`pdwcam lint --rules` lists them)");
        opt.ignore.insert(info->id);
    }
    gcode::LintReport rep;
    if (a.file == "-") {
        if (all.empty())
            throw InputError("standard input", "", "is empty: there is no G-code to check");
        std::istringstream in(all);
        rep = gcode::lint_stream(in, opt);
    } else {
        rep = gcode::lint_file(a.file, opt);
    }
    std::string text = gcode::format_lint_text(rep, a.file, a.max_shown);
    if (!a.json.empty())
        write_file_atomically(a.json, gcode::format_lint_json(rep, a.file));
    if (!a.out.empty() && a.out != "-")
        write_file_atomically(a.out, text); // the report to a file; the terminal stays quiet
    else if (!a.quiet || rep.errors > 0)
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

} // namespace

Command add_lint(CLI::App& app) {
    auto a = std::make_shared<LintArgs>();
    CLI::App* sub =
        app.add_subcommand("lint", "Check G-code against a printer preset and print statistics");
    sub->add_option("gcode", a->file, "G-code file to check (- for standard input)");
    sub->add_option("--printer", a->printer,
                    "Printer preset: embedded name, .json file or PrusaSlicer .ini (default: "
                    "the printer the file names in pdwcam's header or its M862.3 check, else "
                    "prusa-mk3s)");
    sub->add_option("--material", a->material,
                    "Material preset for flow and mass: name, .json or .ini (default: the "
                    "file's pdwcam header, else pla)");
    sub->add_option("--ignore", a->ignore, "Do not report this rule (id or name); repeatable")
        ->take_all();
    sub->add_option("--max-warnings", a->max_warnings,
                    "Fail (exit 1) with more warnings than this");
    sub->add_option("--max-shown", a->max_shown,
                    "Messages shown per rule (default 20; --json has more)");
    sub->add_option("--json", a->json, "Also write the report as JSON to this file");
    sub->add_option("-o,--output", a->out,
                    "Write the text report to this file instead of standard output");
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing when there are no errors");
    sub->add_flag("--rules", a->list_rules, "List the rules and exit");
    return {sub, [a, sub] {
                if (a->list_rules)
                    return run_rules();
                if (a->file.empty()) {
                    std::cerr << sub->help() << "\npdwcam lint: error: no G-code file given\n";
                    return 2;
                }
                return run_lint(*a);
            }};
}

} // namespace pdw::app

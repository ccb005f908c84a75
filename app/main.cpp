// pdwcam command line: registers the subcommands (app/cmd_*.cpp), runs the one given, maps
// errors to exit codes: 0 success, 1 a failed check, 2 bad input or unreadable/unwritable
// files, 3 internal.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"

#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

int main(int argc, char** argv) {
    using namespace pdw;
    CLI::App app{"pdwcam " PDWCAM_VERSION
                 " - compile Programmable Digital Weave designs into G-code.\n\n"
                 "  pdwcam design.json -o part.gcode      compile a design (the main job)\n"
                 "  pdwcam show design.json -o d.svg      draw strands and numbered crossings\n"
                 "  pdwcam preview design.json            predicted stiffness E(theta), nu(theta)\n"
                 "  pdwcam simulate design.json           equilibrium under the design's loads\n"
                 "  pdwcam report design.json            one HTML page: 3D toolpath, stiffness\n"
                 "  pdwcam presets                        list the embedded presets\n"
                 "  pdwcam lint part.gcode                check G-code against a printer\n"
                 "  pdwcam batch sweep.json -o prints/    many variants, plates, manifest\n\n"
                 "Exit codes: 0 ok, 1 failed check, 2 bad input, 3 internal error.",
                 "pdwcam"};
    app.set_version_flag("--version", std::string("pdwcam ") + PDWCAM_VERSION);
    app.require_subcommand(0, 1);

    // The main job without a subcommand: `pdwcam design.json -o part.gcode`.
    std::string design_path, out;
    bool quiet = false, no_validate = false;
    design::PresetChoice presets;
    app.add_option("design", design_path, "Design file (JSON) to compile")->type_name("DESIGN");
    app.add_option("-o,--output", out, "Output G-code file (default: <design>.gcode)")
        ->type_name("FILE");
    app.add_flag("-q,--quiet", quiet, "Print nothing on success");
    app.add_flag("--no-validate", no_validate,
                 "Skip the check by simulation before compiling (connectivity, sliding travel, "
                 "stiffness summary, mechanisms)");
    std::string json;
    app.add_option("--json", json, "Also write what was compiled as JSON")->type_name("FILE");
    std::string report;
    app.add_option("--report", report,
                   "Also write the HTML report of what was compiled (as `pdwcam report`)")
        ->type_name("FILE");
    app::add_preset_options(&app, presets);

    const std::vector<app::Command> commands = {
        app::add_compile(app), app::add_show(app),        app::add_simulate(app),
        app::add_preview(app), app::add_presets(app),     app::add_lint(app),
        app::add_batch(app),   app::add_batch_merge(app), app::add_schema(app),
        app::add_inverse(app), app::add_report(app)};

    app::finish_command_line(app, commands);
    CLI::App* help = app.add_subcommand("help", "Show the help of pdwcam or of one command");
    std::string help_topic;
    help->add_option("command", help_topic, "The command to explain");

    // A mistyped command would otherwise be taken for a design file ("argument not expected").
    if (argc > 1) {
        if (std::string unknown = app::unknown_command(app, argv[1]); !unknown.empty()) {
            std::cerr << "pdwcam: error: " << unknown << "\n";
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0)
            return app.exit(e); // --help, --version
        // Every error starts "pdwcam:" and says where to read more.
        const CLI::App* where = &app;
        for (const app::Command& c : commands)
            if (c.sub->parsed())
                where = c.sub;
        const std::string name = where == &app ? "" : " " + where->get_name();
        std::cerr << "pdwcam" << name << ": error: " << e.what() << "\n(`pdwcam help" << name
                  << "` lists the options)\n";
        return 2;
    }
    if (*help) {
        if (help_topic.empty()) { // app.help() would show the help command's own
            std::cout << app.get_formatter()->make_help(&app, "pdwcam", CLI::AppFormatMode::Normal);
            return 0;
        }
        for (const app::Command& c : commands)
            if (c.sub->get_name() == help_topic) {
                std::cout << c.sub->help();
                return 0;
            }
        std::cerr << "pdwcam: error: " << app::unknown_command(app, help_topic) << "\n";
        return 2;
    }

    try {
        install_cleanup_on_signals();
        app::check_option_values(app);
        for (const app::Command& c : commands)
            if (*c.sub) {
                // The main job's options before a command would be ignored silently.
                for (const char* opt : {"-o", "--json", "--report", "--printer", "--material",
                                        "--process", "--no-validate", "-q"})
                    if (app.count(opt) > 0)
                        throw InputError(opt, "",
                                         std::string("belongs after the command: pdwcam ") +
                                             c.sub->get_name() + " ... " + opt);
                return c.run();
            }
        if (design_path == "-" && out.empty())
            reserve_stdout_for_data();
        if (design_path.empty()) {
            std::cerr << app.help() << "\npdwcam: error: no design file given\n";
            return 2;
        }
        return app::run_compile(design_path, out, quiet, !no_validate, presets, json, report);
    } catch (const Error& e) {
        std::cerr << "pdwcam: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "pdwcam: internal error: " << e.what()
                  << "\n(please report this with the input that caused it)\n";
        return 3;
    }
}

// pdwcam command line: registers the subcommands (app/cmd_*.cpp), runs the one given, maps
// errors to exit codes: 0 success, 1 a failed check, 2 bad input or unreadable/unwritable
// files, 3 internal.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
    using namespace pdw;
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
    app::add_preset_options(&app, presets);

    const app::Command commands[] = {app::add_compile(app),  app::add_show(app),
                                     app::add_simulate(app), app::add_preview(app),
                                     app::add_presets(app),  app::add_lint(app),
                                     app::add_batch(app),    app::add_batch_merge(app)};

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }

    try {
        install_cleanup_on_signals();
        app::check_option_values(app);
        for (const app::Command& c : commands)
            if (*c.sub)
                return c.run();
        if (design_path == "-" && out.empty())
            reserve_stdout_for_data();
        if (design_path.empty()) {
            std::cerr << app.help() << "\nerror: no design file given\n";
            return 2;
        }
        return app::run_compile(design_path, out, quiet, !no_validate, presets);
    } catch (const Error& e) {
        std::cerr << "pdwcam: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "pdwcam: internal error: " << e.what()
                  << "\n(please report this with the input that caused it)\n";
        return 3;
    }
}

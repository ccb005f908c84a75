#pragma once
// The subcommands of the pdwcam command line, one file each (app/cmd_*.cpp): each registers
// its options on the parser and returns what runs it; main.cpp dispatches and maps errors to
// exit codes. Helpers every command shares are declared here too (app/common.cpp).

#include "design/design.hpp"
#include "sim/linear_solver.hpp"

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
}
namespace pdw::gcode {
struct CompileResult;
struct LintOptions;
} // namespace pdw::gcode

namespace pdw::app {

/// A registered subcommand and the function that runs it (returns the exit code).
struct Command {
    CLI::App* sub = nullptr;
    std::function<int()> run;
};

Command add_compile(CLI::App& app);
Command add_show(CLI::App& app);
Command add_simulate(CLI::App& app);
Command add_preview(CLI::App& app);
Command add_presets(CLI::App& app);
Command add_lint(CLI::App& app);
Command add_batch(CLI::App& app);
Command add_batch_merge(CLI::App& app);
Command add_schema(CLI::App& app);
Command add_inverse(CLI::App& app);
Command add_report(CLI::App& app);

/// The main job (also `pdwcam compile`): compile, check by simulation first unless told not
/// to, write the G-code atomically, say what was written.
/// `report` names an HTML report to write beside the G-code ("": none).
int run_compile(const std::string& design_path, std::string out, bool quiet, bool validate,
                const design::PresetChoice& presets = {}, const std::string& json = "",
                const std::string& report = "");

/// What a report predicts besides the print (`pdwcam report`, the main job's `--report`).
struct ReportOptions {
    bool preview = true;  ///< small-strain stiffness of a periodic design
    double strain = 0;    ///< also at this finite strain (0: not)
    int directions = 24;  ///< finite strain's directions
    bool simulate = true; ///< the design's simulation block, when it has one
};
/// What went wrong while predicting (the report shows it; the command exits 1).
struct ReportOutcome {
    std::vector<std::string> failures;
};
/// The report's HTML for a compiled design (`gcode_name`: the G-code file it describes).
std::string render_report(const design::Design& d, const gcode::CompileResult& compiled,
                          const std::string& gcode_name, const ReportOptions& options,
                          ReportOutcome& outcome);

/// What every command has: `--version`, examples after its options in `--help`.
void finish_command_line(CLI::App& app, const std::vector<Command>& commands);
/// A message for a first argument that is neither an option, a command nor a file (a mistyped
/// command: "unknown command \"simualte\"; did you mean \"simulate\"?"); empty otherwise.
std::string unknown_command(const CLI::App& app, const std::string& arg);

// --- shared by the commands (app/common.cpp) ---

/// `--printer`, `--material`, `--process` on a command that reads a design: each replaces the
/// design's own preset (an embedded name, a .json file or a PrusaSlicer .ini).
void add_preset_options(CLI::App* sub, design::PresetChoice& choice);

/// `<design stem><ext>` in the working directory; "-" for a design read from standard input.
std::string default_output(const std::string& design_path, const std::string& ext);

/// Every option given with an empty value is an error (never a silent default); an output
/// option set to "-" reserves standard output for the data.
void check_option_values(const CLI::App& app);

/// Writes each (path, content) whose path is not empty, atomically, and says so.
void write_outputs(const std::vector<std::pair<std::string, std::function<std::string()>>>& files,
                   bool quiet);

/// `preview` and `simulate` predict designs the fabrication planner refuses, so they can be
/// compared; this says so on standard error.
/// Also says where its sliders would be printed with bumps the simulation does not have (a
/// slider brought down to the bed between two of its sliding crossings).
void warn_if_unprintable(const design::Design& d, const std::string& path, bool quiet);

/// The printer and material a G-code file is checked (`lint`) or drawn (`show`) against: the
/// options where given, else what the file says it was made for (pdwcam's header, else the
/// M862.3 printer check), else the defaults. Says which on standard error unless quiet, so a
/// check against the wrong printer is visible.
void choose_gcode_presets(const std::string& head, const std::string& printer_option,
                          const std::string& material_option, bool quiet,
                          const std::string& command, gcode::LintOptions& options);

/// "auto", "planar" or "3d" (already checked by the parser).
design::SimModel model_kind(const std::string& name);

/// `--linear-solver` (preview, simulate): the solver under Newton's method, checked against
/// the names sim::parse_linear_solver knows; `kind` is set when the option is given.
void add_linear_solver_option(CLI::App* sub, sim::LinearSolverKind& kind);

} // namespace pdw::app

// `pdwcam report design.json -o report.html`, and the main job's `--report`: one self-contained
// HTML file with the toolpath in 3D, the strand graph, the predicted stiffness, the simulation
// and the print's statistics and lint.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "job/job.hpp"
#include "report/report.hpp"
#include "sim/report.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <optional>

namespace pdw::app {

std::string render_report(const design::Design& d, const gcode::CompileResult& compiled,
                          const std::string& gcode_name, const ReportOptions& o,
                          ReportOutcome& outcome) {
    report::ReportInputs in;
    in.design = &d;
    in.compiled = &compiled;
    in.gcode_name = gcode_name;
    in.generator = std::string("pdwcam ") + PDWCAM_VERSION;
    std::optional<sim::HomogenizationResult> small, finite;
    if (o.preview) {
        // A design that is not periodic has no stiffness to predict: the report says why.
        try {
            sim::HomogenizationOptions ho;
            small = job::preview(d, ho);
            if (o.strain != 0) {
                ho.strain = o.strain;
                ho.directions = o.directions;
                finite = job::preview(d, ho);
                if (!finite->converged) {
                    const std::string why = "the finite-strain preview at " +
                                            format_number(100 * o.strain, 3) +
                                            " % did not converge: " + finite->reason;
                    outcome.failures.push_back(why);
                    in.preview_note = why;
                    if (finite->converged_count() == 0)
                        finite.reset();
                }
            }
        } catch (const InputError& e) {
            in.preview_note = std::string("no stiffness predicted: ") + e.what();
        }
    } else {
        in.preview_note = "stiffness not predicted (--no-preview)";
    }
    in.small_strain = small ? &*small : nullptr;
    in.finite_strain = finite ? &*finite : nullptr;
    std::optional<sim::SimulationResult> simulated;
    if (d.simulation && o.simulate) {
        sim::SimulationOptions so;
        so.file = d.file;
        simulated = job::simulate(d, compiled.graph, *d.simulation, so);
        if (!simulated->converged)
            outcome.failures.push_back("simulation did not converge: " + simulated->reason);
    } else if (d.simulation) {
        in.simulation_note = "not simulated (--no-simulate)";
    }
    in.simulation = simulated ? &*simulated : nullptr;
    return report::render_html(in);
}

namespace {

struct ReportArgs {
    std::string design, out, gcode;
    bool quiet = false, no_preview = false, no_simulate = false;
    double strain = 0;
    int directions = 24;
    design::PresetChoice presets;
};

int run_report(const ReportArgs& a) {
    const std::string out = a.out.empty() ? default_output(a.design, ".report.html") : a.out;
    design::Design d = design::load_design(a.design, a.presets);
    gcode::CompileResult compiled = job::compile(d);
    ReportOptions o;
    o.preview = !a.no_preview;
    o.simulate = !a.no_simulate;
    o.strain = a.strain;
    o.directions = a.directions;
    ReportOutcome outcome;
    const std::string html = render_report(d, compiled, a.gcode, o, outcome);
    if (!a.gcode.empty())
        write_file_atomically(a.gcode, compiled.gcode.text);
    write_file_atomically(out, html);
    for (const auto& f : outcome.failures)
        std::fprintf(stderr, "pdwcam: report: %s (shown in the report)\n", f.c_str());
    if (!a.quiet)
        std::printf("%s: report of %s (%.1f MB)%s%s\n", out.c_str(), d.name.c_str(),
                    static_cast<double>(html.size()) / 1e6, a.gcode.empty() ? "" : ", G-code ",
                    a.gcode.c_str());
    return outcome.failures.empty() ? 0 : 1;
}

} // namespace

Command add_report(CLI::App& app) {
    auto a = std::make_shared<ReportArgs>();
    CLI::App* sub = app.add_subcommand(
        "report", "Write one self-contained HTML page to look at before printing: the toolpath "
                  "in 3D, the strand graph, the predicted stiffness, the simulation, print "
                  "statistics and lint");
    sub->add_option("design", a->design, "Design file (JSON)")->required();
    sub->add_option("-o,--output", a->out, "Output HTML file (default: <design>.report.html)");
    sub->add_option("--gcode", a->gcode,
                    "Also write the G-code the report describes (the main job's output)");
    sub->add_option("--strain", a->strain,
                    "Also predict the stiffness at this finite strain, e.g. 0.1 (default 0: "
                    "small strain only)")
        ->check(CLI::Range(-0.5, 1.0));
    sub->add_option("--directions", a->directions,
                    "Finite strain: directions over [0, 180) (default 24)")
        ->check(CLI::Range(1, 3600));
    sub->add_flag("--no-preview", a->no_preview, "Leave out the predicted stiffness");
    sub->add_flag("--no-simulate", a->no_simulate,
                  "Leave out the simulation of the design's \"simulation\" block");
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
    add_preset_options(sub, a->presets);
    return {sub, [a] { return run_report(*a); }};
}

} // namespace pdw::app

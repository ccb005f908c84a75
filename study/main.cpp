// pdwcam-study: regenerates docs/speed-accuracy.md and docs/speed-accuracy/ (the charts, the
// CSVs of every point, the failure map and the model table). bench/speed_accuracy.sh runs it.
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "study.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    CLI::App app{"pdwcam-study: the speed-accuracy study (docs/speed-accuracy.md): every "
                 "simulation setting timed against a converged reference, where the solver's "
                 "strategies fail, and which model each scene needs"};
    std::string source = PDWCAM_SOURCE_DIR, out, report, simulation_doc;
    std::string parts = "chart,failures,models";
    pdw::study::StudyOptions so;
    bool quiet = false;
    app.add_option("--source", source, "The repository (examples/), default the one built from");
    app.add_option("-o,--out", out,
                   "Directory for the SVG charts and CSVs (default <source>/docs/speed-accuracy)");
    app.add_option("--report", report,
                   "The Markdown report (default <out>/../speed-accuracy.md, i.e. "
                   "docs/speed-accuracy.md)");
    app.add_option("--simulation-doc", simulation_doc,
                   "Also put the failure map between the lines <!-- failure-map:begin --> and "
                   "<!-- failure-map:end --> of this file (bench/speed_accuracy.sh: "
                   "docs/simulation.md)");
    app.add_option("--parts", parts, "Which parts to run: chart, failures, models (comma list)");
    app.add_flag("--tiny", so.tiny, "One point per case and coarse references (the test suite)");
    app.add_option("--repeats", so.repeats, "Timed runs per point, the median kept (default 3)")
        ->check(CLI::Range(1, 99));
    app.add_option("--only", so.only, "Only these case ids (see docs/speed-accuracy.md)");
    app.add_flag("-q,--quiet", quiet, "No progress lines");
    CLI11_PARSE(app, argc, argv);
    if (out.empty())
        out = source + "/docs/speed-accuracy";
    if (report.empty())
        report = (fs::path(out).parent_path() / "speed-accuracy.md").string();
    so.source_dir = source;
    if (!quiet)
        so.log = [](const std::string& s) {
            std::fprintf(stderr, "%s\n", s.c_str());
            std::fflush(stderr);
        };
    auto has = [&](const char* p) { return parts.find(p) != std::string::npos; };
    try {
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<pdw::study::CaseResult> cases;
        std::vector<pdw::study::FailureRow> failures;
        std::vector<pdw::study::ModelRow> models;
        if (has("chart"))
            cases = pdw::study::run_speed_accuracy(so);
        if (has("failures"))
            failures = pdw::study::run_failure_map(so);
        if (has("models"))
            models = pdw::study::run_model_choice(so);
        const double total =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        fs::create_directories(out);
        for (const auto& c : cases)
            pdw::write_file_atomically(out + "/" + c.id + ".svg", pdw::study::chart_svg(c));
        if (has("chart"))
            pdw::write_file_atomically(out + "/points.csv", pdw::study::points_csv(cases));
        if (has("failures"))
            pdw::write_file_atomically(out + "/failures.csv", pdw::study::failure_csv(failures));
        if (has("models"))
            pdw::write_file_atomically(out + "/models.csv", pdw::study::model_csv(models));
        const fs::path rel =
            fs::absolute(out).lexically_relative(fs::absolute(fs::path(report)).parent_path());
        pdw::write_file_atomically(
            report, pdw::study::report_markdown(cases, failures, models, rel.string(), total));
        if (!simulation_doc.empty() && has("failures")) {
            std::ifstream in(simulation_doc, std::ios::binary);
            if (!in)
                throw pdw::InputError(simulation_doc, "", "cannot read it");
            std::ostringstream text;
            text << in.rdbuf();
            pdw::write_file_atomically(
                simulation_doc,
                pdw::study::replace_marked(text.str(), simulation_doc, "failure-map",
                                           pdw::study::failure_table(failures)));
        }
        if (!quiet)
            std::fprintf(stderr, "wrote %s and %s/ in %.0f s\n", report.c_str(), out.c_str(),
                         total);
        int behind = 0;
        for (const auto& c : cases)
            behind += c.default_margin > 1.1 ? 1 : 0;
        if (behind > 0 && !so.tiny)
            std::fprintf(
                stderr,
                "pdwcam-study: %d case(s) with the default more than 10 %% behind the front\n",
                behind);
        return 0;
    } catch (const pdw::InputError& e) {
        std::fprintf(stderr, "pdwcam-study: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "pdwcam-study: internal error: %s\n", e.what());
        return 3;
    }
}

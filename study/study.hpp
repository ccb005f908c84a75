#pragma once
// The speed-accuracy study (docs/speed-accuracy.md): what each of pdwcam's simulation settings
// costs in time and buys in accuracy, where the solver's strategies fail, and which model each
// scene needs. Produced by `pdwcam-study` (bench/speed_accuracy.sh); the test suite runs it at a
// tiny size so the study cannot rot.

#include <functional>
#include <string>
#include <vector>

namespace pdw::study {

struct StudyOptions {
    std::string source_dir;                      ///< the repository (examples/, study/cases/)
    bool tiny = false;                           ///< one point per case, coarse references (tests)
    int repeats = 3;                             ///< timed runs per point (the median is kept)
    std::vector<std::string> only;               ///< case ids to run (empty: all)
    std::function<void(const std::string&)> log; ///< progress lines
    /// Whether the case `id` is to run (`only` empty, or it names the id).
    bool selected(const std::string& id) const;
    /// A progress line, when there is a log.
    void say(const std::string& line) const;
};

/// One run of one setting: its median wall time and its error against the case's reference.
struct Point {
    std::string knob;    ///< "discretisation", "model", "linear solver", "tolerance", ...
    std::string setting; ///< e.g. "16 edges/link", "planar", "cg"
    bool is_default = false;
    bool converged = true;
    std::string note; ///< why it did not converge, or what it is
    double time_s = 0;
    double error = 0;           ///< relative, against the converged reference
    double error_analytic = -1; ///< relative, against the analytic value (-1: none)
    double value = 0;           ///< E at the case's direction, or the largest displacement
    long dofs = 0, iterations = 0;
    std::string model; ///< the model the run used ("planar", "3d", "3d on 2 x 2 cells")
    /// A setting that skips a check the default makes (the planar model at finite strain: no
    /// out-of-plane stability test), so it is fast only where it happens to be right.
    bool unchecked = false;
};

struct CaseResult {
    std::string id;        ///< e.g. "grid-fused-45-small"
    std::string title;     ///< e.g. "fused grid cell, E(45 deg), small strain"
    std::string metric;    ///< what the error measures
    std::string reference; ///< how the reference was computed
    double reference_time_s = 0;
    double reference_value = 0;
    double analytic_value = -1;
    std::vector<Point> points;
    double default_margin = 0;         ///< front_margin of the default point (1: on the front)
    double default_margin_checked = 0; ///< the same among the settings that are not `unchecked`
};

/// The Pareto front of (time, error): indices of the points no other point beats in both.
/// Failed points are never on it.
std::vector<std::size_t> pareto_front(const std::vector<Point>& points);
/// How far point i lies behind the front: the largest factor by which another point is faster
/// at no worse error (t_i / t_p over the p with e_p <= e_i) or more accurate in no more time
/// (e_i / e_p over the p with t_p <= t_i); errors are floored at 1e-9, what the figures
/// resolve. 1 on the front; "within 10 % of the front" is <= 1.1.
double front_margin(const std::vector<Point>& points, std::size_t i);

/// The chart and tables. run_speed_accuracy times each case's settings.
std::vector<CaseResult> run_speed_accuracy(const StudyOptions& options);

/// One hard case under one rung of the solver ladder.
struct LadderResult {
    bool converged = false;
    long iterations = 0;
    double time_s = 0;
    std::string cause; ///< why it stopped, in a few words
    /// Converged: how far its state is from pdwcam's (the last rung's): E or displacements,
    /// relative as in the chart (-1: not compared).
    double difference = -1;
};
struct FailureRow {
    std::string id, title;
    std::vector<LadderResult> rungs; ///< in the order of ladder_names()
    std::string note;                ///< e.g. for the geometry case, what the code did
};
/// "plain Newton", "+ line search", "+ dynamic regularisation", "+ negative-curvature steps",
/// "+ load stepping" (the last is pdwcam's default).
std::vector<std::string> ladder_names();
std::vector<FailureRow> run_failure_map(const StudyOptions& options);

/// The model pdwcam chose for a scene against the full 3D model at fine resolution.
struct ModelRow {
    std::string id, title;
    std::string chosen; ///< "planar", "3d", "planar cell (1 x 1), checked on 2 x 2"...
    long dofs = 0, sliding = 0, joints = 0;
    double time_s = 0;
    double full_time_s = 0;
    double difference = 0; ///< relative, against the full 3D model at fine resolution (-1: not run)
    double difference_same = 0; ///< relative, against the full 3D model at the same resolution
    std::string note;
};
std::vector<ModelRow> run_model_choice(const StudyOptions& options);

// Outputs.
std::string points_csv(const std::vector<CaseResult>& cases);
std::string chart_svg(const CaseResult& c);
std::string failure_csv(const std::vector<FailureRow>& rows);
std::string model_csv(const std::vector<ModelRow>& rows);
/// The failure map as a Markdown table with its legend (also kept in docs/simulation.md).
std::string failure_table(const std::vector<FailureRow>& failures);
/// `doc` with the text between the lines "<!-- NAME:begin -->" and "<!-- NAME:end -->"
/// replaced by `body`; throws InputError naming `file` when the markers are missing.
std::string replace_marked(const std::string& doc, const std::string& file, const std::string& name,
                           const std::string& body);
/// docs/speed-accuracy.md: the charts (as links to `svg_dir`), the tables and the findings.
std::string report_markdown(const std::vector<CaseResult>& cases,
                            const std::vector<FailureRow>& failures,
                            const std::vector<ModelRow>& models, const std::string& svg_dir,
                            double total_seconds);

} // namespace pdw::study

#include "gcode/compile.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "gcode/lint.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace pdw::gcode {

namespace {

// Process and material values against the printer's and material's limits, where the design is
// read (exit 2 with the JSON path and the limit), so nothing is planned that the printer would
// refuse or clamp. `where` is the JSON pointer of the block a value comes from.
void check_limits(const PresetSet& ps, const design::Design& d) {
    const Printer& pr = ps.printer;
    auto fail = [&](const std::string& where, const std::string& what) {
        throw InputError(d.file, where, what);
    };
    const bool nozzle_from_process = ps.process.nozzle_temp_c >= 0;
    const double nozzle =
        nozzle_from_process ? ps.process.nozzle_temp_c : ps.material.nozzle_temp_c;
    const std::string nozzle_at =
        nozzle_from_process ? "/process/nozzle_temp_c" : "/material/nozzle_temp_c";
    if (nozzle < pr.min_extrusion_temp_c || nozzle > pr.max_nozzle_temp_c)
        fail(nozzle_at, "nozzle temperature " + format_number(nozzle, 1) + " C is outside what " +
                            pr.name + " extrudes at (" + format_number(pr.min_extrusion_temp_c, 0) +
                            " to " + format_number(pr.max_nozzle_temp_c, 0) +
                            " C: below, the firmware refuses to extrude; above, its maximum)");
    const bool bed_from_process = ps.process.bed_temp_c >= 0;
    const double bed = bed_from_process ? ps.process.bed_temp_c : ps.material.bed_temp_c;
    if (bed < 0 || bed > pr.max_bed_temp_c)
        fail(bed_from_process ? "/process/bed_temp_c" : "/material/bed_temp_c",
             "bed temperature " + format_number(bed, 1) + " C is outside " + pr.name + "'s 0 to " +
                 format_number(pr.max_bed_temp_c, 0) + " C");
    const double xy = 60 * std::min(pr.max_feed_mm_per_s.x, pr.max_feed_mm_per_s.y);
    struct Feed {
        const char* key;
        double value, limit;
        const char* axis;
    };
    const Process& pc = ps.process;
    for (const Feed& f :
         {Feed{"strand_feed_mm_per_min", pc.strand_feed_mm_per_min, xy, "X/Y"},
          Feed{"channel_feed_mm_per_min", pc.channel_feed_mm_per_min, xy, "X/Y"},
          Feed{"travel_feed_mm_per_min", pc.travel_feed_mm_per_min, xy, "X/Y"},
          Feed{"z_feed_mm_per_min", pc.z_feed_mm_per_min, 60 * pr.max_feed_mm_per_s.z, "Z"},
          Feed{"retract_feed_mm_per_min", pc.retract_feed_mm_per_min, 60 * pr.max_feed_mm_per_s.e,
               "E"}})
        if (!(f.value > 0) || f.value > f.limit * (1 + 1e-9))
            fail(std::string("/process/") + f.key,
                 format_number(f.value, 1) + " mm/min is outside " + pr.name + "'s " + f.axis +
                     " feed limit (0 to " + format_number(f.limit, 0) +
                     " mm/min; the firmware would clamp it silently)");
}

} // namespace

PresetSet resolve_presets(const design::Design& d) {
    PresetSet ps;
    ps.printer = PresetLibrary::printer(d.printer_json, d.file, "/printer", d.design_dir);
    ps.material = PresetLibrary::material(d.material_json, d.file, "/material", d.design_dir);
    ps.process = PresetLibrary::process(d.process_json, d.file, "/process", d.design_dir);
    check_limits(ps, d);
    return ps;
}

design::GraphOptions graph_options(const Process& process) {
    design::GraphOptions o;
    o.merge_distance_mm = process.strand_width_mm;
    return o;
}

CompileResult compile_design(const design::Design& d, bool self_lint) {
    CompileResult r;
    r.presets = resolve_presets(d);
    r.graph = design::build_strand_graph(d, graph_options(r.presets.process));
    r.toolpath = plan_toolpath(d, r.graph, r.presets);
    JobInfo job;
    job.design_name = d.name;
    job.design_file = std::filesystem::path(d.file).filename().string();
    job.strands = static_cast<int>(r.graph.strands.size());
    job.crossings = static_cast<int>(r.graph.crossings.size());
    for (const auto& c : r.graph.crossings)
        (c.type == design::ConnectionType::Fused ? job.fused : job.sliding)++;
    r.gcode = write_gcode(r.toolpath, r.presets, job);
    if (self_lint) {
        // Our own output must pass our own linter: any error is a bug of ours (exit 3), never
        // a file on disk.
        LintOptions lo;
        lo.printer = r.presets.printer;
        lo.material = r.presets.material;
        std::istringstream in(r.gcode.text);
        LintReport lr = lint_stream(in, lo);
        r.linted = true;
        r.lint_warnings = lr.warnings;
        r.lint_count_by_rule = lr.count_by_rule;
        if (lr.errors > 0) {
            std::string first;
            for (const auto& diag : lr.diagnostics)
                if (diag.severity == Severity::Error) {
                    first =
                        "line " + std::to_string(diag.line) + ": " + diag.rule + " " + diag.message;
                    break;
                }
            throw std::logic_error("the G-code planned for " + d.file +
                                   " fails pdwcam's own lint (" + std::to_string(lr.errors) +
                                   " errors; " + first + ")");
        }
    }
    return r;
}

} // namespace pdw::gcode

#include "gcode/compile.hpp"

#include <filesystem>

namespace pdw::gcode {

PresetSet resolve_presets(const design::Design& d) {
    PresetSet ps;
    ps.printer = PresetLibrary::printer(d.printer_json, d.file, "/printer", d.design_dir);
    ps.material = PresetLibrary::material(d.material_json, d.file, "/material", d.design_dir);
    ps.process = PresetLibrary::process(d.process_json, d.file, "/process", d.design_dir);
    return ps;
}

design::GraphOptions graph_options(const Process& process) {
    design::GraphOptions o;
    o.merge_distance_mm = process.strand_width_mm;
    return o;
}

CompileResult compile_design(const design::Design& d) {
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
    return r;
}

} // namespace pdw::gcode

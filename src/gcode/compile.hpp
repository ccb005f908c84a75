#pragma once
// The fabrication half of the main job: a design (its presets resolved) and its strand graph ->
// toolpath -> G-code text -> pdwcam's own lint of it. The front ends call it through the job
// layer (src/job), which builds the graph with the process's options.

#include "design/strand_graph.hpp"
#include "gcode/toolpath.hpp"
#include "gcode/writer.hpp"
#include "presets/presets.hpp"

#include <cstdint>
#include <map>
#include <string>

namespace pdw::gcode {

struct CompileResult {
    presets::PresetSet presets;
    design::StrandGraph graph;
    Toolpath toolpath;
    WriteResult gcode; ///< with pdwcam's own lint of it (gcode.lint)
};

/// Compiles a parsed design and its strand graph. Throws InputError on designs that cannot be
/// printed, and std::logic_error (an internal error) when `self_lint` and the G-code fails
/// pdwcam's own lint.
CompileResult compile_design(const design::Design& design, design::StrandGraph graph,
                             bool self_lint = true);

} // namespace pdw::gcode

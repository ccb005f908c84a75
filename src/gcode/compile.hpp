#pragma once
// The main job in one call: design -> presets -> strand graph -> toolpath -> G-code text.

#include "design/strand_graph.hpp"
#include "gcode/preset.hpp"
#include "gcode/toolpath.hpp"
#include "gcode/writer.hpp"

#include <cstdint>
#include <map>
#include <string>

namespace pdw::gcode {

/// Resolves the design's printer, material and process references. Throws InputError.
PresetSet resolve_presets(const design::Design& design);

/// Graph options that match the process (strand width as merge distance).
design::GraphOptions graph_options(const Process& process);

struct CompileResult {
    PresetSet presets;
    design::StrandGraph graph;
    Toolpath toolpath;
    WriteResult gcode;
    /// pdwcam's own lint of `gcode` (when compiled with self_lint): warnings by rule, no errors.
    std::uint64_t lint_warnings = 0;
    std::map<std::string, std::uint64_t> lint_count_by_rule;
    bool linted = false;
};

/// Compiles a parsed design. Throws InputError on designs that cannot be printed, and
/// std::logic_error (an internal error) when `self_lint` and the G-code fails pdwcam's own lint.
CompileResult compile_design(const design::Design& design, bool self_lint = true);

} // namespace pdw::gcode

#pragma once
// G-code text from a planned toolpath: header, start/end G-code, ;TYPE: roles, M73 progress.

#include "gcode/lint.hpp"
#include "gcode/toolpath.hpp"
#include "presets/presets.hpp"

#include <string>

namespace pdw::gcode {

struct JobInfo {
    std::string design_name;
    std::string design_file; ///< base name only, so output does not depend on the directory
    int strands = 0, crossings = 0, fused = 0, sliding = 0;
};

struct WriteResult {
    std::string text;
    /// The whole file as `pdwcam lint` counts it (intro line and parking included; heating,
    /// homing and levelling not): the header's figures and the manifest's.
    double motion_time_s = 0;
    double filament_mm = 0, filament_g = 0, filament_cm3 = 0;
    LintReport lint; ///< pdwcam's lint of `text` (line numbers of the whole file)
};

/// Marker lines of the written file: the printer's start G-code follows the machine-limit line
/// carrying JERK_LINE_COMMENT and ends before TOOLPATH_BEGIN; its end G-code follows
/// TOOLPATH_END.
inline constexpr const char* JERK_LINE_COMMENT = " ; sets the jerk limits, mm/sec";
inline constexpr const char* TOOLPATH_BEGIN = "; --- pdwcam toolpath ---";
inline constexpr const char* TOOLPATH_END = "; --- end of toolpath ---";

WriteResult write_gcode(const Toolpath& tp, const presets::PresetSet& presets, const JobInfo& job);

} // namespace pdw::gcode

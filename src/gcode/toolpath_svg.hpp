#pragma once
#include "gcode/toolpath.hpp"
#include "presets/presets.hpp"

#include <string>

namespace pdw::gcode {

/// Top view of the planned toolpath on the bed, coloured by role (bottom strands, lifted
/// strands, channels, travel).
std::string render_toolpath_svg(const Toolpath& tp, const presets::Printer& printer,
                                const std::string& title);

} // namespace pdw::gcode

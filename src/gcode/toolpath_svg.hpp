#pragma once
#include "gcode/lint.hpp"
#include "gcode/toolpath.hpp"
#include "presets/presets.hpp"

#include <istream>
#include <string>
#include <vector>

namespace pdw::gcode {

/// A toolpath as pictures draw it: straight segments in print order, each with its role,
/// from pdwcam's plan or read back from any G-code file.
struct DrawnPath {
    struct Segment {
        Vec3 a, b;
        bool extruding = false;
        int role = 0; ///< index into roles
    };
    std::vector<std::string> roles; ///< names: pdwcam's ("Bottom strand", ...) or a file's ;TYPE:
    std::vector<Segment> segments;
};

/// The planned toolpath's linear moves.
DrawnPath drawn_path(const Toolpath& tp);
/// A G-code file's motion as `pdwcam lint` interprets it (its positioning and extrusion modes,
/// arcs as chords), with the roles of its ;TYPE: comments (pdwcam's role comments where they
/// refine them), checked against `options`' printer; `lint` receives the file's lint report.
/// `path` "-" is standard input. Throws IoError when it cannot be read or is empty.
DrawnPath read_drawn_path(const std::string& path, LintOptions options, LintReport* lint = nullptr);

/// Top view on the bed, coloured by role (pdwcam's colours for its roles, a palette for a
/// slicer's), travel dashed, lift-overs outlined, with the legend, a scale bar and the part's
/// footprint on the bed.
std::string render_toolpath_svg(const DrawnPath& path, const presets::Printer& printer,
                                const std::string& title);
std::string render_toolpath_svg(const Toolpath& tp, const presets::Printer& printer,
                                const std::string& title);

} // namespace pdw::gcode

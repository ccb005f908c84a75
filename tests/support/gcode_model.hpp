#pragma once
// A small, independent G-code interpreter for tests: it reads what pdwcam wrote back into moves
// with absolute positions, so properties are checked on the file itself, not on the planner.

#include <string>
#include <vector>

namespace pdw::test {

struct ParsedMove {
    int line = 0;
    double x0 = 0, y0 = 0, z0 = 0; ///< start
    double x = 0, y = 0, z = 0;    ///< end
    double e = 0;                  ///< relative extrusion of this move
    double f = 0;                  ///< feed in mm/min
    std::string type;              ///< last ;TYPE: seen ("" before the first)
    bool in_body = false;          ///< between "; --- pdwcam toolpath ---" and its end
    double length_xyz() const;
};

struct ParsedGcode {
    std::vector<ParsedMove> moves;
    std::vector<std::string> lines;
    int first_extrusion_line = 0;
    int m109_line = 0, m190_line = 0; ///< first wait-for-temperature lines
    double m109_temp = 0, m190_temp = 0;
    bool relative_e = false;
};

/// Parses G-code text (G0/G1, G90, G92, M82/M83, M109, M190, ;TYPE:).
ParsedGcode parse_gcode(const std::string& text);

/// Reads a file in the source tree (relative to the project root).
std::string source_file(const std::string& relative);
/// All example design paths, sorted.
std::vector<std::string> example_files();
/// The design files (*.json) of a directory of the source tree, sorted.
std::vector<std::string> design_files(const std::string& relative_dir);

} // namespace pdw::test

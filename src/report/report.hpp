#pragma once
// `pdwcam report`: one self-contained HTML file (no network; three.js and every script inline)
// that shows a design before it is printed: the toolpath in 3D in print order, the strand graph,
// the predicted stiffness, the simulation when the design has one, print statistics and lint.

#include "design/design.hpp"
#include "gcode/compile.hpp"
#include "sim/homogenize.hpp"
#include "sim/simulate.hpp"

#include <string>

namespace pdw::report {

/// What a report shows; everything but the design and its compile is optional.
struct ReportInputs {
    const design::Design* design = nullptr;
    const gcode::CompileResult* compiled = nullptr;
    std::string gcode_name; ///< the G-code file it describes ("" when none was written)
    const sim::HomogenizationResult* small_strain = nullptr;
    const sim::HomogenizationResult* finite_strain = nullptr;
    std::string preview_note; ///< why there is no stiffness ("not periodic: ...")
    const sim::SimulationResult* simulation = nullptr;
    std::string simulation_note; ///< why there is no simulation
    std::string generator;       ///< "pdwcam 0.x" for the footer
};

/// The whole HTML document.
std::string render_html(const ReportInputs& in);

/// The data the page draws, as JSON (for tests): toolpath arrays, crossings, statistics, lint,
/// stiffness samples and the simulation's polylines.
std::string report_data_json(const ReportInputs& in);

} // namespace pdw::report

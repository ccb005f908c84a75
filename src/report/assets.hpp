#pragma once
// The report's scripts and style, embedded at build time (generated source): three.js and its
// OrbitControls from Debian's libjs-three (pinned by the distribution: r111), pdwcam's own page
// script and style sheet from share/report/.
#include "presets/embedded.hpp"

#include <vector>

namespace pdw::report {

using presets::EmbeddedFile;

/// Keyed by the file name up to its first dot: "three", "OrbitControls", "report-app",
/// "report-style".
const std::vector<EmbeddedFile>& embedded_report_assets();

} // namespace pdw::report

#pragma once
// The JSON Schemas of docs/ (design.schema.json, schemas/*.schema.json), embedded at build time
// (generated source) for `pdwcam schema`.
#include "presets/embedded.hpp"

#include <vector>

namespace pdw::app {

using presets::EmbeddedFile;

/// Keyed by the file name up to its first dot: "design", "output-lint", "preset", "sweep".
const std::vector<EmbeddedFile>& embedded_schema_files();

} // namespace pdw::app

#pragma once
// Every JSON output of pdwcam (--json of lint, preview, simulate, show; batch manifests) starts
// with "pdwcam_output": {"kind": KIND, "version": OUTPUT_VERSION} and follows the JSON Schema
// docs/schemas/output-KIND.schema.json (`pdwcam schema output KIND` prints it). A change that
// could break a reader of one kind raises its version.

#include <string>
#include <string_view>

namespace pdw {

inline constexpr int OUTPUT_VERSION = 1;

/// The "pdwcam_output" member's value as JSON text.
inline std::string output_tag_json(std::string_view kind) {
    return "{\"kind\": \"" + std::string(kind) +
           "\", \"version\": " + std::to_string(OUTPUT_VERSION) + "}";
}

} // namespace pdw

#pragma once
#include <string_view>
#include <vector>

namespace pdw::presets {

struct EmbeddedFile {
    std::string_view name;
    std::string_view text;
};

/// The JSON files of presets/, embedded at build time (generated source).
const std::vector<EmbeddedFile>& embedded_preset_files();

} // namespace pdw::presets

#pragma once
// PrusaSlicer profiles (.ini) as pdwcam presets: `--printer my.ini`, `--material my.ini`, or a
// design's "printer": "my.ini". The profile becomes the JSON object of an ordinary preset, so
// the same checks apply to it as to a preset file.

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace pdw::presets {

/// Reads a PrusaSlicer .ini as a preset of `kind` ("printer" or "material"). `spec` is the path,
/// optionally followed by "#NAME" to pick the section [printer:NAME] / [filament:NAME] of a
/// config bundle. The file may be a single profile (PrusaSlicer's user profile or "Export
/// Config" file: flat key = value lines) or a bundle; `inherits` is resolved within the file.
/// Printer: bed_shape, max_print_height, nozzle_diameter, printer_model, machine limits (the
/// normal-mode values), start/end G-code with PrusaSlicer's placeholders we can fill turned
/// into ours; travel limits and the purge area from the bed and the positions the start and
/// end G-code reach. Material: temperatures (first layer first: a weave is one layer),
/// density, volumetric flow. Throws InputError naming the file, the key or the G-code line and
/// what is wrong (an unknown placeholder, a PrusaSlicer macro, a non-rectangular bed...).
/// `file`/`pointer` locate the reference for messages.
nlohmann::json prusa_ini_preset(const std::string& spec, const std::string& kind,
                                const std::string& file, const std::string& pointer);

/// True for a reference to a PrusaSlicer profile: a path ending in ".ini" (optionally followed
/// by "#NAME").
bool is_prusa_ini(const std::string& spec);

} // namespace pdw::presets

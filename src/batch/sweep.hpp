#pragma once
// Design sweeps: a base design and parameters to vary -> named variants (design JSON texts).

#include <string>
#include <vector>

namespace pdw {
class JsonObject;
}

namespace pdw::batch {

struct Parameter {
    std::string name;    ///< short name used in variant names, e.g. "pitch"
    std::string pointer; ///< JSON pointer into the design, e.g. "/patterns/0/pitch_mm"
    std::vector<std::string> values_json; ///< each value as JSON text
    std::vector<std::string> labels;      ///< each value as it appears in names ("3.5", "FS-SF")
    std::string json_path;                ///< where the parameter is in the sweep file
};

struct Variant {
    std::string name;                ///< stable, readable, at most 46 characters (+ ".gcode")
    std::vector<std::string> labels; ///< one per parameter
    std::string design_json;         ///< the base design with the values applied
    std::size_t index = 0;           ///< position in the full (unsharded) sweep
    std::string error;               ///< a parameter that does not fit the design, if any
};

struct Sweep {
    std::string file, name, base_dir;
    std::string base_json; ///< the base design
    std::string base_file; ///< where it came from, for messages
    std::vector<Parameter> parameters;
    double plate_spacing_mm = 6;
};

/// Reads a sweep file. Throws InputError (file, JSON pointer) on bad input, including empty
/// ranges and unknown keys in the sweep itself.
Sweep load_sweep(const std::string& path);
Sweep parse_sweep(const std::string& text, const std::string& file);

/// One entry of a "parameters" list (sweeps; `pdwcam inverse` targets, which refuse
/// `all_cell_combinations` when `allow_cells` is false: the cell is what they search).
Parameter parse_parameter(JsonObject o, bool allow_cells);
/// The design at the object's "base": a path relative to `base_dir` (its normalised path in
/// `base_file`) or an inline design (`base_file` = the object's file); as compact JSON text.
std::string read_base(JsonObject& o, const std::string& base_dir, std::string& base_file);
/// `base_json` with parameter i set to its value pick[i]; a path that does not exist in the
/// base sets `error` (the first such, naming `file` and the parameter) and is skipped.
std::string apply_values(const std::string& base_json, const std::vector<Parameter>& parameters,
                         const std::vector<std::size_t>& pick, const std::string& file,
                         std::string* error);

/// The value index of each parameter in combination `index` (the first parameter varies
/// slowest): the order of expand()'s variants and of `pdwcam inverse`'s combinations.
std::vector<std::size_t> combination(const std::vector<Parameter>& parameters, std::size_t index);

/// Every combination of the parameters' values, in order (the first parameter varies slowest).
std::vector<Variant> expand(const Sweep& sweep);

/// A name that fits the MK3's SD card: [A-Za-z0-9._-], at most `max_len` characters, a short
/// hash of the full name appended when it had to be cut.
std::string sd_card_name(const std::string& wanted, std::size_t max_len);

} // namespace pdw::batch

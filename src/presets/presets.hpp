#pragma once
// Printer, material and process presets: plain structs read from JSON (embedded or user files).

#include "core/geometry.hpp"

#include <string>
#include <vector>

namespace pdw {
class JsonObject; // core/json_reader.hpp
}

namespace pdw::presets {

struct Range {
    double min = 0, max = 0;
    bool contains(double v, double eps = 1e-9) const { return v >= min - eps && v <= max + eps; }
};

struct Axes4 {
    double x = 0, y = 0, z = 0, e = 0;
};

struct Printer {
    std::string name, description, model;
    double nozzle_diameter_mm = 0.4;
    /// The nozzle's body as the lint and the channel planner see it: a flat tip of this
    /// diameter, widening above it as a cone of this half-angle from the vertical (an E3D V6
    /// brass nozzle: 1 mm tip widening to 4 mm over 2 mm, 37 degrees).
    double nozzle_tip_diameter_mm = 1.0, nozzle_cone_half_angle_deg = 37;
    double filament_diameter_mm = 1.75;
    Range bed_x, bed_y;     ///< printable bed area
    Range purge_x, purge_y; ///< area where the start G-code may extrude (intro line)
    double max_height_mm = 210;
    Range limit_x, limit_y, limit_z; ///< firmware travel limits (clamped silently beyond)
    Axes4 max_feed_mm_per_s, max_accel_mm_per_s2, jerk_mm_per_s;
    double accel_extruding = 1250, accel_retract = 1250, accel_travel = 1250;
    double min_extrusion_temp_c = 175, max_nozzle_temp_c = 305, max_bed_temp_c = 125;
    double max_extrusion_length_mm = 200;
    Vec3 position_after_start{0, 0, 0.2}; ///< nozzle position at the end of start_gcode
    double park_clearance_mm = 30;        ///< {park_z_mm}: this far above the part
    /// Time estimates for what the motion planner cannot see (lint statistics).
    double homing_s = 15, mesh_leveling_s = 45;
    double nozzle_heating_c_per_s = 2.0, bed_heating_c_per_s = 0.5;
    std::vector<std::string> start_gcode, end_gcode;
};

struct Material {
    std::string name, description;
    double nozzle_temp_c = 180, bed_temp_c = 60;
    /// The nozzle temperature is chosen on purpose, however close to the printer's
    /// cold-extrusion limit (the paper's PLA at 180 C): lint does not warn W001 about it in
    /// files pdwcam made with this material.
    bool nozzle_temp_deliberate = false;
    double density_g_per_cm3 = 1.24;
    double max_volumetric_flow_mm3_per_s = 15;
    double youngs_modulus_mpa = 3500, poisson_ratio = 0.4;
};

/// Which way the long half of a channel (the extension) points along its bottom strand.
enum class ChannelSide {
    MoreRoom, ///< towards more free strand before the next crossing's zone (default)
    Forward,  ///< the bottom strand's own direction (rows +x, columns +y, loops anticlockwise)
    Backward  ///< against it
};

/// A channel side from a JSON object's key ("more_room", "forward" or "backward"; `fallback`
/// where the key is absent; a clear error naming the key otherwise), for the process and for
/// a pattern's own choice alike.
ChannelSide read_channel_side(JsonObject& o, const std::string& key, ChannelSide fallback);

struct Process {
    std::string name, description;
    double strand_width_mm = 0.5, strand_height_mm = 0.5;
    /// The nozzle runs this much lower than the strand height on the bed (the bead, the same
    /// cross-section, is pressed wider onto it for adhesion); everything laid on a bottom
    /// strand is measured from its top, that nozzle height.
    double first_layer_squish_mm = 0.0;
    /// The nozzle height of a strand on the bed: the top of a bottom strand.
    double bed_nozzle_z() const { return strand_height_mm - first_layer_squish_mm; }
    double strand_feed_mm_per_min = 600, channel_feed_mm_per_min = 300;
    double travel_feed_mm_per_min = 3000, z_feed_mm_per_min = 720;
    double lift_gap_mm = 0.3;        ///< gap between a bottom strand's top and the lifted strand
    double max_lifted_span_mm = 100; ///< a slider stays lifted between sliding crossings up to
                                     ///< this span, else it comes down between them
    double lift_ramp_mm = 1.0;       ///< horizontal length of each lift ramp
    double lift_margin_mm = 0.1;     ///< extra horizontal clearance before a ramp starts down
    /// On-bed strand at each open end before its first lift or channel foot.
    double anchor_mm = 3.0;
    /// Where a strand is printed in pieces, the later one laps over the earlier one's end.
    double joint_overlap_mm = 1.0;
    double fused_lift_mm = 0.0;         ///< nozzle raise when laying a strand onto another (fused)
    double channel_height_mm = 1.0;     ///< clear opening above the bottom strand at the apex
    double channel_half_base_mm = 1.2;  ///< first half of the channel base (minimum)
    double channel_extension = 0.2;     ///< second half = first half * (1 + extension)
    double channel_max_growth = 3.0;    ///< the first half may grow to this x half base
    double channel_clearance_mm = 0.15; ///< clearance of the channel's underside over the slider
    double channel_max_height_mm = 2.0; ///< the clear height may grow to this to keep clearance
    /// A channel's feet lie far enough from its slider that the nozzle's body (the printer's
    /// tip and cone) clears the slider where it lands on them (the first half grows).
    bool channel_clear_nozzle_body = true;
    ChannelSide channel_long_side = ChannelSide::MoreRoom;
    /// The share of the channel feed the firmware keeps through the apex turn (0: a sharp
    /// apex, as the paper; above 0 the turn is rounded in as many segments as that takes).
    double channel_apex_speed_fraction = 0.0;
    double travel_clearance_mm = 0.4; ///< travel height above everything printed so far
    double retract_length_mm = 0.8, retract_feed_mm_per_min = 2100;
    double fan_percent = 0, bridge_fan_percent = 100;
    /// Overrides of the material's temperatures (negative: use the material's).
    double nozzle_temp_c = -1, bed_temp_c = -1;
};

/// The three presets a compile uses, and the names they came from.
struct PresetSet {
    Printer printer;
    Material material;
    Process process;
};

/// Looks up presets. `design_dir` resolves relative preset file paths.
class PresetLibrary {
  public:
    /// Summary rows for `pdwcam presets`: kind, name, description.
    struct Info {
        std::string kind, name, description;
    };
    static std::vector<Info> list();
    /// The JSON text of an embedded preset (any kind) by name; empty if unknown.
    static std::string embedded_text(const std::string& name);

    /// `spec_json`: JSON text of a preset reference: "name", "path/file.json", or an object
    /// (optionally with "inherits"). `file`/`pointer` locate it for messages.
    static Printer printer(const std::string& spec_json, const std::string& file,
                           const std::string& pointer, const std::string& base_dir);
    static Material material(const std::string& spec_json, const std::string& file,
                             const std::string& pointer, const std::string& base_dir);
    /// Process: the object's keys override `inherits` (default "pdw-paper").
    static Process process(const std::string& spec_json, const std::string& file,
                           const std::string& pointer, const std::string& base_dir);
    /// The embedded printer preset made for a printer model (the name its firmware checks,
    /// M862.3 P "MK4S"); empty if none is.
    static std::string printer_for_model(const std::string& model);
    /// A printer preset by name or file path (for `--printer`).
    static Printer printer_by_name_or_file(const std::string& name_or_path);
    /// A material preset by name or file path (for `--material`).
    static Material material_by_name_or_file(const std::string& name_or_path);
};

/// Expands {placeholders} in a start/end G-code line. Throws InputError on an unknown one.
std::string expand_template(const std::string& line,
                            const std::vector<std::pair<std::string, std::string>>& vars,
                            const std::string& preset_name);

/// Process and material values against the printer's limits (nozzle and bed temperatures,
/// feeds): throws InputError naming `file`, the JSON path of the value and the limit.
void check_limits(const PresetSet& presets, const std::string& file);

/// Every value of the three presets as canonical text (one "key=value" per line), so two
/// preset sets that would compile differently never describe alike; for fingerprints (`batch
/// --resume`). A new preset field belongs here too.
std::string describe(const PresetSet& presets);

} // namespace pdw::presets

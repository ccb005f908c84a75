// Preset JSON -> Printer / Material / Process structs; embedded lookup; inheritance.
#include "presets/presets.hpp"

#include "core/atomic_file.hpp"
#include "core/json_reader.hpp"
#include "core/text.hpp"
#include "presets/embedded.hpp"
#include "presets/prusa_ini.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

namespace pdw::presets {

using nlohmann::json;

namespace {

struct Source {
    json doc;
    std::string file;    // where it came from, for messages
    std::string pointer; // JSON pointer of the preset inside that file ("" for a whole file)
};

/// The embedded preset files, parsed once: (document, its text).
const std::vector<std::pair<json, std::string_view>>& embedded_docs() {
    static const std::vector<std::pair<json, std::string_view>> docs = [] {
        std::vector<std::pair<json, std::string_view>> v;
        for (const auto& f : embedded_preset_files())
            v.emplace_back(json::parse(f.text), f.text);
        return v;
    }();
    return docs;
}

const json* embedded(const std::string& kind, const std::string& name) {
    for (const auto& [d, text] : embedded_docs())
        if (d.value("kind", "") == kind && d.value("name", "") == name)
            return &d;
    return nullptr;
}

std::vector<std::string> embedded_names(const std::string& kind) {
    std::vector<std::string> out;
    for (const auto& [d, text] : embedded_docs())
        if (d.value("kind", "") == kind)
            out.push_back(d.value("name", ""));
    return out;
}

bool looks_like_path(const std::string& s) {
    return s.find('/') != std::string::npos ||
           (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0);
}

Source resolve(const json& spec, const std::string& kind, const std::string& file,
               const std::string& pointer, const std::string& base_dir,
               std::vector<std::string>& chain);

Source resolve_name(const std::string& name, const std::string& kind, const std::string& file,
                    const std::string& pointer, const std::string& base_dir,
                    std::vector<std::string>& chain) {
    if (is_prusa_ini(name)) {
        std::filesystem::path p(name);
        if (p.is_relative() && !base_dir.empty())
            p = std::filesystem::path(base_dir) / p;
        const std::string spec = p.lexically_normal().string();
        json doc = prusa_ini_preset(spec, kind, file, pointer);
        const std::string path = spec.substr(0, spec.find('#'));
        return resolve(doc, kind, path, "", std::filesystem::path(path).parent_path().string(),
                       chain);
    }
    if (looks_like_path(name)) {
        std::filesystem::path p(name);
        if (p.is_relative() && !base_dir.empty())
            p = std::filesystem::path(base_dir) / p;
        std::string path = p.lexically_normal().string();
        // Files inheriting from each other: name the whole chain, not "nested too deeply".
        std::error_code ec;
        const std::filesystem::path canon = std::filesystem::weakly_canonical(path, ec);
        const std::string id = ec ? path : canon.string();
        if (std::find(chain.begin(), chain.end(), id) != chain.end()) {
            std::string cycle;
            for (auto it = std::find(chain.begin(), chain.end(), id); it != chain.end(); ++it)
                cycle += *it + " -> ";
            throw InputError(file, pointer, "preset inheritance cycle: " + cycle + id);
        }
        chain.push_back(id);
        std::string text;
        try {
            text = read_file(path);
        } catch (const IoError& e) {
            throw InputError(file, pointer, std::string(e.what()));
        }
        json doc = parse_json_text(text, path);
        if (!doc.is_object())
            throw InputError(path, "/", "a preset file must hold a JSON object");
        return resolve(doc, kind, path, "", p.parent_path().string(), chain);
    }
    const json* doc = embedded(kind, name);
    if (!doc) {
        std::string near = nearest_word(name, embedded_names(kind));
        throw InputError(
            file, pointer,
            "unknown " + kind + " preset \"" + name + "\"" +
                (near.empty() ? "" : "; did you mean \"" + near + "\"?") +
                " (`pdwcam presets` lists them; a file path must end in .json, or .ini for a "
                "PrusaSlicer profile)");
    }
    // An embedded preset may inherit another one (pdw-authors from pdw-paper).
    const std::string id = "<embedded " + kind + " preset " + name + ">";
    if (std::find(chain.begin(), chain.end(), id) != chain.end())
        throw InputError(file, pointer, "preset inheritance cycle through " + id);
    chain.push_back(id);
    return resolve(*doc, kind, id, "", "", chain);
}

Source resolve(const json& spec, const std::string& kind, const std::string& file,
               const std::string& pointer, const std::string& base_dir,
               std::vector<std::string>& chain) {
    if (chain.size() > 16)
        throw InputError(file, pointer, "preset inheritance is nested too deeply (a cycle?)");
    if (spec.is_string())
        return resolve_name(spec.get<std::string>(), kind, file, pointer, base_dir, chain);
    if (!spec.is_object())
        throw InputError(file, pointer,
                         "expected a preset name, a .json file path or an object, got " +
                             json_type_name(spec));
    json child = spec;
    if (child.contains("kind") && child["kind"] != kind)
        throw InputError(file, pointer + "/kind",
                         "expected a " + kind + " preset, got kind " + child["kind"].dump());
    if (!child.contains("inherits"))
        return {child, file, pointer};
    const json& parent_ref = child["inherits"];
    if (!parent_ref.is_string())
        throw InputError(file, pointer + "/inherits", "expected a preset name or file path");
    Source parent = resolve_name(parent_ref.get<std::string>(), kind, file, pointer + "/inherits",
                                 base_dir, chain);
    child.erase("inherits");
    json merged = parent.doc;
    merged.merge_patch(child);
    if (!child.contains("name") && !child.empty())
        merged["name"] = parent.doc.value("name", "") + "+overrides";
    return {merged, file, pointer};
}

} // namespace

ChannelSide read_channel_side(JsonObject& o, const std::string& key, ChannelSide fallback) {
    if (!o.has(key))
        return fallback;
    const std::string side = o.one_of(key, {"more_room", "forward", "backward"}, "");
    return side == "forward"    ? ChannelSide::Forward
           : side == "backward" ? ChannelSide::Backward
                                : ChannelSide::MoreRoom;
}

namespace {

Range read_range(JsonObject& o, const std::string& key) {
    const json& v = o.raw(key);
    Vec2 r = json_vec2(v, o.file(), o.pointer(key));
    if (!(r.x < r.y))
        o.fail(key, "expected [min, max] with min < max");
    return {r.x, r.y};
}

void read_box(JsonObject& o, const std::string& key, Range& x, Range& y) {
    JsonObject b = o.object(key);
    x = read_range(b, "x");
    y = read_range(b, "y");
    b.finish();
}

/// Machine limits no printer exceeds: a value past them is a typo (and would be written into
/// the G-code's M201/M204/M205 as a number the firmware cannot read).
constexpr double MAX_FEED_MM_PER_S = 10000, MAX_ACCEL_MM_PER_S2 = 1e6, MAX_JERK_MM_PER_S = 1e4;

double bounded(JsonObject& o, const std::string& key, double max) {
    const double v = o.positive(key);
    if (v > max)
        o.fail(key, format_number(v, 3) + " is beyond any printer's machine limits (at most " +
                        format_number(max, 0) + ")");
    return v;
}

Axes4 read_axes(JsonObject& o, const std::string& key, double max) {
    JsonObject a = o.object(key);
    Axes4 r{bounded(a, "x", max), bounded(a, "y", max), bounded(a, "z", max), bounded(a, "e", max)};
    a.finish();
    return r;
}

std::vector<std::string> read_lines(JsonObject& o, const std::string& key) {
    const json& v = o.array(key);
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_string())
            throw InputError(o.file(), o.pointer(key) + "/" + std::to_string(i),
                             "expected a G-code line (string)");
        std::string line = v[i].get<std::string>();
        // G92 may reset E; setting X, Y or Z would shift every position of the toolpath after it.
        std::istringstream words(line.substr(0, line.find(';')));
        std::string cmd, w;
        words >> cmd;
        if (cmd == "G92" || cmd == "g92")
            while (words >> w)
                if (!w.empty() && std::string("XYZxyz").find(w[0]) != std::string::npos)
                    throw InputError(o.file(), o.pointer(key) + "/" + std::to_string(i),
                                     "\"" + line + "\" redefines the " + std::string(1, w[0]) +
                                         " position: the toolpath after it would be shifted "
                                         "(only G92 E is allowed in a printer's G-code)");
        out.push_back(std::move(line));
    }
    return out;
}

void read_common(JsonObject& o, std::string& name, std::string& description) {
    o.string("kind", "");
    name = o.string("name", "custom");
    description = o.string("description", "");
}

Printer parse_printer(const Source& src) {
    JsonObject o(src.doc, src.file, src.pointer);
    Printer p;
    read_common(o, p.name, p.description);
    p.model = o.string("model", "");
    p.nozzle_diameter_mm = o.positive("nozzle_diameter_mm");
    p.nozzle_tip_diameter_mm = o.positive("nozzle_tip_diameter_mm", 1.0);
    p.nozzle_cone_half_angle_deg = o.in_range("nozzle_cone_half_angle_deg", 37, 0, 85);
    if (p.nozzle_tip_diameter_mm < p.nozzle_diameter_mm)
        o.fail("nozzle_tip_diameter_mm", "the nozzle's tip (" +
                                             format_number(p.nozzle_tip_diameter_mm, 3) +
                                             " mm) cannot be narrower than its orifice (" +
                                             format_number(p.nozzle_diameter_mm, 3) + " mm)");
    p.filament_diameter_mm = o.positive("filament_diameter_mm");
    read_box(o, "bed_mm", p.bed_x, p.bed_y);
    if (o.has("purge_area_mm"))
        read_box(o, "purge_area_mm", p.purge_x, p.purge_y);
    p.max_height_mm = o.positive("max_height_mm");
    {
        JsonObject t = o.object("travel_limits_mm");
        p.limit_x = read_range(t, "x");
        p.limit_y = read_range(t, "y");
        p.limit_z = read_range(t, "z");
        t.finish();
    }
    p.max_feed_mm_per_s = read_axes(o, "max_feed_mm_per_s", MAX_FEED_MM_PER_S);
    p.max_accel_mm_per_s2 = read_axes(o, "max_acceleration_mm_per_s2", MAX_ACCEL_MM_PER_S2);
    p.jerk_mm_per_s = read_axes(o, "jerk_mm_per_s", MAX_JERK_MM_PER_S);
    {
        JsonObject a = o.object("acceleration_mm_per_s2");
        p.accel_extruding = bounded(a, "extruding", MAX_ACCEL_MM_PER_S2);
        p.accel_retract = bounded(a, "retract", MAX_ACCEL_MM_PER_S2);
        p.accel_travel = bounded(a, "travel", MAX_ACCEL_MM_PER_S2);
        a.finish();
    }
    p.min_extrusion_temp_c = o.positive("min_extrusion_temp_c");
    p.max_nozzle_temp_c = o.positive("max_nozzle_temp_c");
    p.max_bed_temp_c = o.positive("max_bed_temp_c");
    p.max_extrusion_length_mm = o.positive("max_extrusion_length_mm", 200);
    if (o.has("position_after_start_mm")) {
        const json& v = o.raw("position_after_start_mm");
        if (!v.is_array() || v.size() != 3)
            o.fail("position_after_start_mm", "expected [x, y, z]");
        for (std::size_t i = 0; i < 3; ++i) {
            double d = json_number(v[i], o.file(),
                                   o.pointer("position_after_start_mm") + "/" + std::to_string(i));
            (i == 0   ? p.position_after_start.x
             : i == 1 ? p.position_after_start.y
                      : p.position_after_start.z) = d;
        }
    }
    p.park_clearance_mm = o.non_negative("park_clearance_mm", 30);
    p.homing_s = o.non_negative("homing_s", 15);
    p.mesh_leveling_s = o.non_negative("mesh_leveling_s", 45);
    p.nozzle_heating_c_per_s = o.positive("nozzle_heating_c_per_s", 2.0);
    p.bed_heating_c_per_s = o.positive("bed_heating_c_per_s", 0.5);
    p.start_gcode = read_lines(o, "start_gcode");
    p.end_gcode = read_lines(o, "end_gcode");
    o.finish();
    if (!(p.bed_x.min >= p.limit_x.min && p.bed_x.max <= p.limit_x.max &&
          p.bed_y.min >= p.limit_y.min && p.bed_y.max <= p.limit_y.max))
        throw InputError(src.file, src.pointer + "/bed_mm",
                         "the bed must lie inside the travel limits");
    return p;
}

Material parse_material(const Source& src) {
    JsonObject o(src.doc, src.file, src.pointer);
    Material m;
    read_common(o, m.name, m.description);
    m.nozzle_temp_c = o.in_range("nozzle_temp_c", 0, 1, 500);
    m.bed_temp_c = o.in_range("bed_temp_c", 0, 0, 200);
    m.nozzle_temp_deliberate = o.boolean("nozzle_temp_deliberate", false);
    m.density_g_per_cm3 = o.positive("density_g_per_cm3");
    m.max_volumetric_flow_mm3_per_s = o.positive("max_volumetric_flow_mm3_per_s", 15);
    m.youngs_modulus_mpa = o.positive("youngs_modulus_mpa", 3500);
    m.poisson_ratio = o.in_range("poisson_ratio", 0.4, 0.0, 0.5);
    o.finish();
    return m;
}

Process parse_process(const Source& src) {
    JsonObject o(src.doc, src.file, src.pointer);
    Process p;
    read_common(o, p.name, p.description);
    p.strand_width_mm = o.in_range("strand_width_mm", 0.5, 0.1, 3.0);
    p.strand_height_mm = o.in_range("strand_height_mm", 0.5, 0.05, 3.0);
    if (!(p.strand_height_mm > 0) || !(p.strand_width_mm > 0))
        o.fail("strand_width_mm", "must be positive");
    p.strand_feed_mm_per_min = o.positive("strand_feed_mm_per_min", 600);
    p.channel_feed_mm_per_min = o.positive("channel_feed_mm_per_min", 300);
    p.travel_feed_mm_per_min = o.positive("travel_feed_mm_per_min", 3000);
    p.z_feed_mm_per_min = o.positive("z_feed_mm_per_min", 720);
    p.lift_gap_mm = o.non_negative("lift_gap_mm", 0.3);
    p.max_lifted_span_mm = o.non_negative("max_lifted_span_mm", 100);
    p.lift_ramp_mm = o.positive("lift_ramp_mm", 1.0);
    p.lift_margin_mm = o.non_negative("lift_margin_mm", 0.1);
    p.first_layer_squish_mm = o.non_negative("first_layer_squish_mm", 0.0);
    if (p.first_layer_squish_mm > 0.5 * p.strand_height_mm)
        o.fail("first_layer_squish_mm", "a squish of " + format_number(p.first_layer_squish_mm, 3) +
                                            " mm is more than half the strand height (" +
                                            format_number(p.strand_height_mm, 3) +
                                            " mm): the bead would be pressed flat");
    p.anchor_mm = o.in_range("anchor_mm", 3.0, 0.0, 100.0);
    p.joint_overlap_mm = o.in_range("joint_overlap_mm", 1.0, 0.0, 20.0);
    p.channel_long_side = read_channel_side(o, "channel_long_side", ChannelSide::MoreRoom);
    p.fused_lift_mm = o.non_negative("fused_lift_mm", 0.0);
    double per_width = o.positive("channel_height_per_width", 2.0);
    p.channel_height_mm = o.positive("channel_height_mm", per_width * p.strand_width_mm);
    p.channel_half_base_mm = o.positive("channel_half_base_mm", 1.2);
    p.channel_extension = o.in_range("channel_extension", 0.2, 0.0, 2.0);
    p.channel_max_growth = o.in_range("channel_max_growth", 3.0, 1.0, 20.0);
    p.channel_clearance_mm = o.non_negative("channel_clearance_mm", 0.15);
    p.channel_max_height_mm = o.positive("channel_max_height_mm",
                                         std::max(2 * p.channel_height_mm, 4 * p.strand_width_mm));
    p.channel_clear_nozzle_body = o.boolean("channel_clear_nozzle_body", true);
    p.channel_apex_speed_fraction = o.in_range("channel_apex_speed_fraction", 0.0, 0.0, 0.9);
    p.travel_clearance_mm = o.positive("travel_clearance_mm", 0.4);
    p.retract_length_mm = o.in_range("retract_length_mm", 0.8, 0.0, 10.0);
    p.retract_feed_mm_per_min = o.positive("retract_feed_mm_per_min", 2100);
    p.fan_percent = o.in_range("fan_percent", 0, 0, 100);
    p.bridge_fan_percent = o.in_range("bridge_fan_percent", 100, 0, 100);
    p.nozzle_temp_c = o.in_range("nozzle_temp_c", -1, 1, 500);
    p.bed_temp_c = o.in_range("bed_temp_c", -1, 0, 200);
    o.finish();
    if (p.lift_gap_mm + p.strand_height_mm + p.channel_clearance_mm >= p.channel_max_height_mm)
        throw InputError(src.file, src.pointer + "/channel_max_height_mm",
                         "no channel up to " + format_fixed(p.channel_max_height_mm, 3) +
                             " mm clear height can enclose a lifted strand of height " +
                             format_fixed(p.strand_height_mm, 3) + " mm with a lift gap of " +
                             format_fixed(p.lift_gap_mm, 3) + " mm and a clearance of " +
                             format_fixed(p.channel_clearance_mm, 3) + " mm");
    if (p.channel_max_height_mm < p.channel_height_mm)
        throw InputError(src.file, src.pointer + "/channel_max_height_mm",
                         "is below channel_height_mm (" + format_fixed(p.channel_height_mm, 3) +
                             " mm)");
    return p;
}

json parse_spec(const std::string& spec_json) {
    return json::parse(spec_json);
}

} // namespace

std::vector<PresetLibrary::Info> PresetLibrary::list() {
    std::vector<Info> out;
    for (const auto& [d, text] : embedded_docs())
        out.push_back({d.value("kind", ""), d.value("name", ""), d.value("description", "")});
    return out;
}

std::string PresetLibrary::embedded_text(const std::string& name) {
    for (const auto& [d, text] : embedded_docs())
        if (d.value("name", "") == name)
            return std::string(text);
    return "";
}

Printer PresetLibrary::printer(const std::string& spec_json, const std::string& file,
                               const std::string& pointer, const std::string& base_dir) {
    std::vector<std::string> chain;
    return parse_printer(resolve(parse_spec(spec_json), "printer", file, pointer, base_dir, chain));
}

Material PresetLibrary::material(const std::string& spec_json, const std::string& file,
                                 const std::string& pointer, const std::string& base_dir) {
    std::vector<std::string> chain;
    return parse_material(
        resolve(parse_spec(spec_json), "material", file, pointer, base_dir, chain));
}

Process PresetLibrary::process(const std::string& spec_json, const std::string& file,
                               const std::string& pointer, const std::string& base_dir) {
    json spec = parse_spec(spec_json);
    if (spec.is_object() && !spec.contains("inherits"))
        spec["inherits"] = "pdw-paper";
    std::vector<std::string> chain;
    return parse_process(resolve(spec, "process", file, pointer, base_dir, chain));
}

std::string PresetLibrary::printer_for_model(const std::string& model) {
    if (model.empty())
        return "";
    for (const auto& [d, text] : embedded_docs())
        if (d.value("kind", "") == "printer") {
            const std::string name = d.value("name", "");
            if (printer(json(name).dump(), "<embedded>", "", "").model == model)
                return name;
        }
    return "";
}

Printer PresetLibrary::printer_by_name_or_file(const std::string& name_or_path) {
    return printer(json(name_or_path).dump(), "--printer", "", "");
}

Material PresetLibrary::material_by_name_or_file(const std::string& name_or_path) {
    return material(json(name_or_path).dump(), "--material", "", "");
}

std::string expand_template(const std::string& line,
                            const std::vector<std::pair<std::string, std::string>>& vars,
                            const std::string& preset_name) {
    std::string out;
    for (std::size_t i = 0; i < line.size(); ++i) {
        if (line[i] != '{') {
            out += line[i];
            continue;
        }
        std::size_t close = line.find('}', i);
        if (close == std::string::npos)
            throw InputError(preset_name, "", "unterminated placeholder in G-code line: " + line);
        std::string key = line.substr(i + 1, close - i - 1);
        bool found = false;
        for (const auto& [k, v] : vars)
            if (k == key) {
                out += v;
                found = true;
            }
        if (!found) {
            std::vector<std::string> names;
            for (const auto& kv : vars)
                names.push_back(kv.first);
            std::string near = nearest_word(key, names);
            throw InputError(preset_name, "",
                             "unknown placeholder {" + key + "} in G-code line \"" + line + "\"" +
                                 (near.empty() ? "" : "; did you mean {" + near + "}?"));
        }
        i = close;
    }
    return out;
}

// Process and material values against the printer's and material's limits, where the design is
// read (exit 2 with the JSON path and the limit), so nothing is planned that the printer would
// refuse or clamp. `where` is the JSON pointer of the block a value comes from.
void check_limits(const PresetSet& ps, const std::string& file) {
    const Printer& pr = ps.printer;
    auto fail = [&](const std::string& where, const std::string& what) {
        throw InputError(file, where, what);
    };
    const bool nozzle_from_process = ps.process.nozzle_temp_c >= 0;
    const double nozzle =
        nozzle_from_process ? ps.process.nozzle_temp_c : ps.material.nozzle_temp_c;
    const std::string nozzle_at =
        nozzle_from_process ? "/process/nozzle_temp_c" : "/material/nozzle_temp_c";
    if (nozzle < pr.min_extrusion_temp_c || nozzle > pr.max_nozzle_temp_c)
        fail(nozzle_at, "nozzle temperature " + format_number(nozzle, 1) + " C is outside what " +
                            pr.name + " extrudes at (" + format_number(pr.min_extrusion_temp_c, 0) +
                            " to " + format_number(pr.max_nozzle_temp_c, 0) +
                            " C: below, the firmware refuses to extrude; above, its maximum)");
    const bool bed_from_process = ps.process.bed_temp_c >= 0;
    const double bed = bed_from_process ? ps.process.bed_temp_c : ps.material.bed_temp_c;
    if (bed < 0 || bed > pr.max_bed_temp_c)
        fail(bed_from_process ? "/process/bed_temp_c" : "/material/bed_temp_c",
             "bed temperature " + format_number(bed, 1) + " C is outside " + pr.name + "'s 0 to " +
                 format_number(pr.max_bed_temp_c, 0) + " C");
    const double xy = 60 * std::min(pr.max_feed_mm_per_s.x, pr.max_feed_mm_per_s.y);
    struct Feed {
        const char* key;
        double value, limit;
        const char* axis;
    };
    const Process& pc = ps.process;
    for (const Feed& f :
         {Feed{"strand_feed_mm_per_min", pc.strand_feed_mm_per_min, xy, "X/Y"},
          Feed{"channel_feed_mm_per_min", pc.channel_feed_mm_per_min, xy, "X/Y"},
          Feed{"travel_feed_mm_per_min", pc.travel_feed_mm_per_min, xy, "X/Y"},
          Feed{"z_feed_mm_per_min", pc.z_feed_mm_per_min, 60 * pr.max_feed_mm_per_s.z, "Z"},
          Feed{"retract_feed_mm_per_min", pc.retract_feed_mm_per_min, 60 * pr.max_feed_mm_per_s.e,
               "E"}})
        if (!(f.value > 0) || f.value > f.limit * (1 + 1e-9))
            fail(std::string("/process/") + f.key,
                 format_number(f.value, 1) + " mm/min is outside " + pr.name + "'s " + f.axis +
                     " feed limit (0 to " + format_number(f.limit, 0) +
                     " mm/min; the firmware would clamp it silently)");
}

std::string describe(const PresetSet& ps) {
    std::string out;
    auto num = [&](const char* key, double v) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", v);
        out += std::string(key) + "=" + buf + "\n";
    };
    auto text = [&](const char* key, const std::string& v) {
        out += std::string(key) + "=" + single_line(v) + "\n";
    };
    auto range = [&](const char* key, const Range& r) {
        num(key, r.min);
        num(key, r.max);
    };
    auto axes = [&](const char* key, const Axes4& a) {
        for (double v : {a.x, a.y, a.z, a.e})
            num(key, v);
    };
    const Printer& pr = ps.printer;
    text("printer", pr.name);
    text("printer.model", pr.model);
    num("nozzle_diameter_mm", pr.nozzle_diameter_mm);
    num("nozzle_tip_diameter_mm", pr.nozzle_tip_diameter_mm);
    num("nozzle_cone_half_angle_deg", pr.nozzle_cone_half_angle_deg);
    num("filament_diameter_mm", pr.filament_diameter_mm);
    range("bed_x", pr.bed_x);
    range("bed_y", pr.bed_y);
    range("purge_x", pr.purge_x);
    range("purge_y", pr.purge_y);
    num("max_height_mm", pr.max_height_mm);
    range("limit_x", pr.limit_x);
    range("limit_y", pr.limit_y);
    range("limit_z", pr.limit_z);
    axes("max_feed", pr.max_feed_mm_per_s);
    axes("max_accel", pr.max_accel_mm_per_s2);
    axes("jerk", pr.jerk_mm_per_s);
    num("accel_extruding", pr.accel_extruding);
    num("accel_retract", pr.accel_retract);
    num("accel_travel", pr.accel_travel);
    num("min_extrusion_temp_c", pr.min_extrusion_temp_c);
    num("max_nozzle_temp_c", pr.max_nozzle_temp_c);
    num("max_bed_temp_c", pr.max_bed_temp_c);
    num("max_extrusion_length_mm", pr.max_extrusion_length_mm);
    num("position_after_start", pr.position_after_start.x);
    num("position_after_start", pr.position_after_start.y);
    num("position_after_start", pr.position_after_start.z);
    num("park_clearance_mm", pr.park_clearance_mm);
    num("homing_s", pr.homing_s);
    num("mesh_leveling_s", pr.mesh_leveling_s);
    num("nozzle_heating_c_per_s", pr.nozzle_heating_c_per_s);
    num("bed_heating_c_per_s", pr.bed_heating_c_per_s);
    for (const auto& l : pr.start_gcode)
        text("start_gcode", l);
    for (const auto& l : pr.end_gcode)
        text("end_gcode", l);
    const Material& m = ps.material;
    text("material", m.name);
    num("material.nozzle_temp_c", m.nozzle_temp_c);
    num("material.bed_temp_c", m.bed_temp_c);
    num("nozzle_temp_deliberate", m.nozzle_temp_deliberate ? 1 : 0);
    num("density_g_per_cm3", m.density_g_per_cm3);
    num("max_volumetric_flow_mm3_per_s", m.max_volumetric_flow_mm3_per_s);
    num("youngs_modulus_mpa", m.youngs_modulus_mpa);
    num("poisson_ratio", m.poisson_ratio);
    const Process& pc = ps.process;
    text("process", pc.name);
    num("strand_width_mm", pc.strand_width_mm);
    num("strand_height_mm", pc.strand_height_mm);
    num("strand_feed_mm_per_min", pc.strand_feed_mm_per_min);
    num("channel_feed_mm_per_min", pc.channel_feed_mm_per_min);
    num("travel_feed_mm_per_min", pc.travel_feed_mm_per_min);
    num("z_feed_mm_per_min", pc.z_feed_mm_per_min);
    num("lift_gap_mm", pc.lift_gap_mm);
    num("max_lifted_span_mm", pc.max_lifted_span_mm);
    num("lift_ramp_mm", pc.lift_ramp_mm);
    num("lift_margin_mm", pc.lift_margin_mm);
    num("anchor_mm", pc.anchor_mm);
    num("joint_overlap_mm", pc.joint_overlap_mm);
    num("channel_long_side", static_cast<double>(pc.channel_long_side));
    num("first_layer_squish_mm", pc.first_layer_squish_mm);
    num("fused_lift_mm", pc.fused_lift_mm);
    num("channel_height_mm", pc.channel_height_mm);
    num("channel_half_base_mm", pc.channel_half_base_mm);
    num("channel_extension", pc.channel_extension);
    num("channel_max_growth", pc.channel_max_growth);
    num("channel_clearance_mm", pc.channel_clearance_mm);
    num("channel_max_height_mm", pc.channel_max_height_mm);
    num("channel_clear_nozzle_body", pc.channel_clear_nozzle_body ? 1 : 0);
    num("channel_apex_speed_fraction", pc.channel_apex_speed_fraction);
    num("travel_clearance_mm", pc.travel_clearance_mm);
    num("retract_length_mm", pc.retract_length_mm);
    num("retract_feed_mm_per_min", pc.retract_feed_mm_per_min);
    num("fan_percent", pc.fan_percent);
    num("bridge_fan_percent", pc.bridge_fan_percent);
    num("process.nozzle_temp_c", pc.nozzle_temp_c);
    num("process.bed_temp_c", pc.bed_temp_c);
    return out;
}

} // namespace pdw::presets

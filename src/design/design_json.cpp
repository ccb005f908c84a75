// Design JSON -> Design structs. The only file of src/design that sees nlohmann-json.
#include "core/atomic_file.hpp"
#include "core/json_reader.hpp"
#include "core/text.hpp"
#include "design/design.hpp"
#include "design/pattern_types.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace pdw::design {

using nlohmann::json;

const char* to_string(ConnectionType t) {
    return t == ConnectionType::Fused ? "fused" : "sliding";
}

namespace {

ConnectionType parse_type(JsonObject& o, const std::string& key) {
    std::string s = o.one_of(key, {"fused", "sliding"}, "");
    return s == "fused" ? ConnectionType::Fused : ConnectionType::Sliding;
}

SliderRule parse_slider_value(const std::string& s) {
    if (s == "horizontal")
        return {SliderRule::Kind::Horizontal, ""};
    if (s == "vertical")
        return {SliderRule::Kind::Vertical, ""};
    if (s == "first")
        return {SliderRule::Kind::First, ""};
    if (s == "second")
        return {SliderRule::Kind::Second, ""};
    if (s == "self")
        return {SliderRule::Kind::Self, ""};
    return {SliderRule::Kind::Named, s};
}

std::optional<SliderRule> parse_slider(JsonObject& o) {
    if (!o.has("slider"))
        return std::nullopt;
    std::string s = o.string("slider");
    if (s.empty())
        o.fail("slider", "must not be empty (use \"horizontal\", \"vertical\", \"first\", "
                         "\"second\", \"self\" or a strand or pattern id)");
    return parse_slider_value(s);
}

ConnectionSpec parse_cell_code(const json& v, const std::string& file, const std::string& ptr) {
    if (!v.is_string())
        throw InputError(file, ptr,
                         "expected a connection code (F, S, H, V, S1 or S2), got " +
                             json_type_name(v));
    std::string s = v.get<std::string>();
    if (s == "F" || s == "fused")
        return {ConnectionType::Fused, std::nullopt};
    if (s == "S" || s == "sliding")
        return {ConnectionType::Sliding, std::nullopt};
    if (s == "H")
        return {ConnectionType::Sliding, SliderRule{SliderRule::Kind::Horizontal, ""}};
    if (s == "V")
        return {ConnectionType::Sliding, SliderRule{SliderRule::Kind::Vertical, ""}};
    if (s == "S1")
        return {ConnectionType::Sliding, SliderRule{SliderRule::Kind::First, ""}};
    if (s == "S2")
        return {ConnectionType::Sliding, SliderRule{SliderRule::Kind::Second, ""}};
    throw InputError(file, ptr,
                     "unknown connection code \"" + s +
                         "\" (F = fused, S = sliding, H = horizontal strand slides, "
                         "V = vertical strand slides, S1/S2 = first/second strand slides)");
}

CellAssignment parse_cell(JsonObject o) {
    CellAssignment cell;
    cell.json_path = o.pointer();
    const json& types = o.array("types");
    if (types.empty())
        o.fail("types", "must list at least one row");
    cell.rows = static_cast<int>(types.size());
    for (std::size_t j = 0; j < types.size(); ++j) {
        std::string rp = o.pointer("types") + "/" + std::to_string(j);
        if (!types[j].is_array() || types[j].empty())
            throw InputError(o.file(), rp, "each row must be a non-empty array of codes");
        if (j > 0 && types[j].size() != types[0].size())
            throw InputError(o.file(), rp,
                             "row has " + std::to_string(types[j].size()) +
                                 " entries, the first row has " + std::to_string(types[0].size()));
        std::vector<std::vector<ConnectionSpec>> row;
        for (std::size_t i = 0; i < types[j].size(); ++i) {
            std::string ep = rp + "/" + std::to_string(i);
            const json& e = types[j][i];
            std::vector<ConnectionSpec> specs;
            if (e.is_array()) {
                if (e.empty())
                    throw InputError(o.file(), ep, "per-crossing list must not be empty");
                for (std::size_t k = 0; k < e.size(); ++k)
                    specs.push_back(parse_cell_code(e[k], o.file(), ep + "/" + std::to_string(k)));
            } else {
                specs.push_back(parse_cell_code(e, o.file(), ep));
            }
            row.push_back(std::move(specs));
        }
        cell.types.push_back(std::move(row));
    }
    cell.columns = static_cast<int>(cell.types[0].size());
    // Rows are written top row first, as a person reads a picture; store bottom row first.
    std::reverse(cell.types.begin(), cell.types.end());
    o.finish();
    return cell;
}

ConnectionRules parse_rules(JsonObject o, bool is_curve) {
    ConnectionRules r;
    r.json_path = o.pointer();
    if (o.has("default"))
        r.default_type = parse_type(o, "default");
    r.slider = parse_slider(o);
    if (o.has("cell"))
        r.cell = parse_cell(o.object("cell"));
    if (is_curve && o.has("tip"))
        r.tip = parse_type(o, "tip");
    o.finish();
    return r;
}

CrossingOverride parse_override(JsonObject o) {
    CrossingOverride ov;
    ov.json_path = o.pointer();
    if (o.has("crossing"))
        ov.crossing_id = o.integer("crossing", 1, 100000000);
    ov.at_mm = o.opt_vec2("at_mm");
    if (ov.crossing_id.has_value() == ov.at_mm.has_value())
        throw InputError(o.file(), o.pointer(),
                         "an override names its crossing by \"crossing\" (its id) or by "
                         "\"at_mm\" (a position), exactly one of the two");
    ov.tolerance_mm = o.positive("tolerance_mm", 1.0);
    ov.spec.type = parse_type(o, "type");
    ov.spec.slider = parse_slider(o);
    if (ov.spec.type == ConnectionType::Fused && ov.spec.slider)
        o.fail("slider", "a fused crossing has no slider");
    o.finish();
    return ov;
}

void check_id(JsonObject& o, const std::string& id) {
    if (id.empty())
        o.fail("id", "must not be empty");
    for (char c : id)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
            o.fail("id", "\"" + id + "\" may contain only letters, digits, '_' and '-'");
}

Pattern parse_pattern(JsonObject o, std::size_t index) {
    Pattern p;
    p.json_path = o.pointer();
    std::string type = o.one_of("type", detail::pattern_type_names(), "");
    if (type.empty())
        o.raw("type"); // reports the missing key
    p.id = o.string("id", type + std::to_string(index + 1));
    check_id(o, p.id);
    p.offset_mm = o.opt_vec2("offset_mm").value_or(Vec2{});
    p.rotation_deg = o.in_range("rotation_deg", 0.0, -360.0, 360.0);
    if (o.has("channel_long_side"))
        p.channel_long_side =
            presets::read_channel_side(o, "channel_long_side", presets::ChannelSide::MoreRoom);
    p.shape = detail::parse_pattern_shape(o, type);
    if (o.has("connections"))
        p.connections = parse_rules(o.object("connections"), is_single_strand(p));
    o.finish();
    return p;
}

Vec3 parse_vec3(JsonObject& o, const std::string& key, bool allow_2d) {
    const json& v = o.raw(key);
    if (!v.is_array() || (v.size() != 3 && !(allow_2d && v.size() == 2)))
        o.fail(key, std::string("expected [x, y") + (allow_2d ? "] or [x, y, z]" : ", z]") +
                        ", got " + json_type_name(v));
    double c[3] = {0, 0, 0};
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
            throw InputError(o.file(), o.pointer(key) + "/" + std::to_string(i),
                             "expected a finite number, got " + json_type_name(v[i]));
        c[i] = v[i].get<double>();
    }
    return {c[0], c[1], c[2]};
}

NodeSelector parse_selector(JsonObject& o) {
    NodeSelector s;
    s.json_path = o.pointer();
    if (o.has("region")) {
        JsonObject r = o.object("region");
        Vec2 lo = r.vec2("min_mm"), hi = r.vec2("max_mm");
        if (lo.x > hi.x || lo.y > hi.y)
            r.fail("max_mm", "must not be below min_mm in x or y");
        s.region = Box2{lo.x, lo.y, hi.x, hi.y};
        r.finish();
    }
    s.at_mm = o.opt_vec2("at_mm");
    if (o.has("strands")) {
        const json& a = o.array("strands");
        for (std::size_t i = 0; i < a.size(); ++i) {
            if (!a[i].is_string() || a[i].get<std::string>().empty())
                throw InputError(o.file(), o.pointer("strands") + "/" + std::to_string(i),
                                 "expected a strand or pattern id, got " + json_type_name(a[i]));
            s.strands.push_back(a[i].get<std::string>());
        }
    }
    if (s.region.has_value() == s.at_mm.has_value())
        throw InputError(o.file(), o.pointer(),
                         "give exactly one of \"region\" ({\"min_mm\": [x, y], \"max_mm\": "
                         "[x, y]}) or \"at_mm\" ([x, y])");
    return s;
}

template <class F> void each_object(JsonObject& o, const std::string& key, F&& f) {
    if (!o.has(key))
        return;
    const json& a = o.array(key);
    for (std::size_t i = 0; i < a.size(); ++i) {
        JsonObject e(a[i], o.file(), o.pointer(key) + "/" + std::to_string(i));
        f(e);
        e.finish();
    }
}

SimulationSpec parse_simulation(JsonObject o) {
    SimulationSpec sim;
    sim.json_path = o.pointer();
    each_object(o, "fix", [&](JsonObject& e) {
        FixSpec f;
        f.where = parse_selector(e);
        f.rotations = e.boolean("rotations", true);
        sim.fix.push_back(f);
    });
    each_object(o, "displace", [&](JsonObject& e) {
        DisplacementSpec d;
        d.where = parse_selector(e);
        d.by_mm = parse_vec3(e, "by_mm", true);
        sim.displace.push_back(d);
    });
    each_object(o, "forces", [&](JsonObject& e) {
        ForceSpec f;
        f.where = parse_selector(e);
        f.force_n = parse_vec3(e, "force_N", true);
        sim.forces.push_back(f);
    });
    each_object(o, "axial_forces", [&](JsonObject& e) {
        AxialForceSpec a;
        a.json_path = e.pointer();
        a.strand = e.string("strand");
        a.at_start = e.one_of("end", {"start", "end"}, "start") == "start";
        a.force_n = e.number("force_N");
        a.guided = e.boolean("guided", true);
        sim.axial_forces.push_back(a);
    });
    sim.steps = o.integer("steps", 10, 1, 10000);
    std::string m = o.one_of("model", {"auto", "planar", "3d"}, "auto");
    sim.model = m == "planar" ? SimModel::Planar : m == "3d" ? SimModel::Full3D : SimModel::Auto;
    // Absent: chosen from the geometry by the simulator (0 here).
    sim.max_edge_mm = o.has("max_edge_mm") ? o.in_range("max_edge_mm", 1.0, 0.001, 100.0) : 0.0;
    o.finish();
    return sim;
}

} // namespace

Design parse_design(const std::string& json_text, const std::string& file,
                    const PresetChoice& choice) {
    json doc = parse_json_text(json_text, file);
    JsonObject o(doc, file, "");
    Design d;
    d.file = file;
    if (!o.has("pdwcam"))
        throw InputError(file, "/",
                         "missing \"pdwcam\": " + std::to_string(DESIGN_FORMAT_VERSION) +
                             " (the design format version)");
    int version = o.integer("pdwcam", 1, 1000);
    if (version != DESIGN_FORMAT_VERSION)
        o.fail("pdwcam", "design format version " + std::to_string(version) +
                             " is not supported by this pdwcam (it reads version " +
                             std::to_string(DESIGN_FORMAT_VERSION) + ")");
    std::string stem = std::filesystem::path(file).stem().string();
    d.name = o.string("name", stem.empty() ? "design" : stem);
    d.design_dir = std::filesystem::path(file).parent_path().string();
    // Preset references are resolved once the rest of the design is known to be well formed.
    const std::string printer_ref = o.has("printer") ? o.raw("printer").dump() : "\"prusa-mk3s\"";
    const std::string material_ref = o.has("material") ? o.raw("material").dump() : "\"pla\"";
    std::string process_ref = "{}";
    if (o.has("process")) {
        const json& p = o.raw("process");
        if (!p.is_object() && !p.is_string())
            o.fail("process",
                   "expected a preset name, a preset file or an object, got " + json_type_name(p));
        process_ref = p.dump();
    }
    if (o.has("placement")) {
        JsonObject pl = o.object("placement");
        d.placement.center_mm = pl.opt_vec2("center_mm");
        d.placement.rotation_deg = pl.in_range("rotation_deg", 0.0, -360.0, 360.0);
        pl.finish();
    }
    if (o.has("connections"))
        d.connections = parse_rules(o.object("connections"), false);
    const json& pats = o.array("patterns");
    if (pats.empty())
        o.fail("patterns", "a design needs at least one pattern");
    for (std::size_t i = 0; i < pats.size(); ++i) {
        JsonObject po(pats[i], file, "/patterns/" + std::to_string(i));
        d.patterns.push_back(parse_pattern(std::move(po), i));
        for (std::size_t k = 0; k < i; ++k)
            if (d.patterns[k].id == d.patterns[i].id)
                throw InputError(file, "/patterns/" + std::to_string(i) + "/id",
                                 "duplicate pattern id \"" + d.patterns[i].id + "\" (also " +
                                     d.patterns[k].json_path + ")");
    }
    if (o.has("overrides")) {
        const json& ovs = o.array("overrides");
        for (std::size_t i = 0; i < ovs.size(); ++i)
            d.overrides.push_back(
                parse_override(JsonObject(ovs[i], file, "/overrides/" + std::to_string(i))));
    }
    if (o.has("simulation"))
        d.simulation = parse_simulation(o.object("simulation"));
    o.finish();
    using presets::PresetLibrary;
    d.presets.printer =
        choice.printer.empty()
            ? PresetLibrary::printer(printer_ref, file, "/printer", d.design_dir)
            : PresetLibrary::printer(json(choice.printer).dump(), "--printer", "", "");
    d.presets.material =
        choice.material.empty()
            ? PresetLibrary::material(material_ref, file, "/material", d.design_dir)
            : PresetLibrary::material(json(choice.material).dump(), "--material", "", "");
    d.presets.process =
        choice.process.empty()
            ? PresetLibrary::process(process_ref, file, "/process", d.design_dir)
            : PresetLibrary::process(json(choice.process).dump(), "--process", "", "");
    presets::check_limits(d.presets, file);
    return d;
}

Design load_design(const std::string& path, const PresetChoice& choice) {
    // A design is a description, not data: anything past 32 MB is refused before it is parsed
    // (a 2.4-million-point curve took seconds and hundreds of MB only to be read).
    constexpr std::uintmax_t MAX_BYTES = 32u << 20;
    std::error_code ec;
    if (path != "-" && std::filesystem::is_regular_file(path, ec) &&
        std::filesystem::file_size(path, ec) > MAX_BYTES)
        throw InputError(path, "",
                         "is " + std::to_string(std::filesystem::file_size(path, ec) >> 20) +
                             " MB; a design file may be at most 32 MB (thin the curves' points)");
    std::string text = read_file(path);
    if (text.size() > MAX_BYTES)
        throw InputError(path, "", "is larger than 32 MB; a design file may be at most 32 MB");
    return parse_design(text, path, choice);
}

} // namespace pdw::design

// PrusaSlicer .ini profiles -> pdwcam preset JSON (see prusa_ini.hpp).
#include "presets/prusa_ini.hpp"

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "presets/presets.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <vector>

namespace pdw::presets {

using nlohmann::json;

namespace {

using Section = std::map<std::string, std::string>;

struct IniFile {
    std::string path;
    Section flat;                                          ///< keys before any section
    std::vector<std::pair<std::string, Section>> sections; ///< "printer:NAME" -> keys
};

std::string trim(std::string s) {
    auto sp = [](unsigned char c) { return std::isspace(c) != 0; };
    while (!s.empty() && sp(static_cast<unsigned char>(s.back())))
        s.pop_back();
    std::size_t i = 0;
    while (i < s.size() && sp(static_cast<unsigned char>(s[i])))
        ++i;
    return s.substr(i);
}

/// PrusaSlicer writes multi-line values on one line with C escapes (\n, \", \\).
std::string unescape(std::string v) {
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"')
        v = v.substr(1, v.size() - 2);
    std::string out;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i] == '\\' && i + 1 < v.size()) {
            char c = v[++i];
            out += c == 'n' ? '\n' : c == 't' ? '\t' : c == 'r' ? '\r' : c;
        } else {
            out += v[i];
        }
    }
    return out;
}

/// The lines of `text`, without their line ends (\n or \r\n).
std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        lines.push_back(std::move(line));
    }
    return lines;
}

IniFile read_ini(const std::string& path, const std::string& file, const std::string& pointer) {
    std::string text;
    try {
        text = read_file(path);
    } catch (const IoError& e) {
        throw InputError(file, pointer, std::string(e.what()));
    }
    IniFile ini;
    ini.path = path;
    Section* cur = &ini.flat;
    int n = 0;
    for (const std::string& line : split_lines(text)) {
        ++n;
        std::string t = trim(line);
        if (t.empty() || t[0] == '#' || t[0] == ';')
            continue;
        if (t.front() == '[') {
            if (t.back() != ']')
                throw InputError(path, "line " + std::to_string(n),
                                 "a section header must end in ]");
            ini.sections.emplace_back(t.substr(1, t.size() - 2), Section{});
            cur = &ini.sections.back().second;
            continue;
        }
        std::size_t eq = t.find('=');
        if (eq == std::string::npos)
            throw InputError(path, "line " + std::to_string(n),
                             "expected \"key = value\" (is this a PrusaSlicer .ini file?)");
        (*cur)[trim(t.substr(0, eq))] = unescape(trim(t.substr(eq + 1)));
    }
    return ini;
}

/// The keys of section `name` ("printer:NAME") with its `inherits` resolved in the file.
Section resolve_section(const IniFile& ini, const std::string& type, const std::string& name,
                        std::vector<std::string>& chain) {
    if (std::find(chain.begin(), chain.end(), name) != chain.end())
        throw InputError(ini.path, "[" + type + ":" + name + "]",
                         "inheritance cycle through " + name);
    chain.push_back(name);
    const Section* own = nullptr;
    for (const auto& [sec, keys] : ini.sections)
        if (sec == type + ":" + name)
            own = &keys;
    if (!own)
        throw InputError(ini.path, "[" + type + ":" + chain.front() + "]",
                         "inherits \"" + name +
                             "\", which this file does not define (import a "
                             "profile exported from PrusaSlicer, which has every value)");
    Section out;
    auto it = own->find("inherits");
    if (it != own->end()) {
        std::string parents = it->second;
        std::size_t start = 0;
        while (start <= parents.size()) {
            std::size_t semi = parents.find(';', start);
            std::string p = trim(parents.substr(start, semi == std::string::npos ? std::string::npos
                                                                                 : semi - start));
            if (!p.empty())
                for (const auto& [k, v] : resolve_section(ini, type, p, chain))
                    out[k] = v;
            if (semi == std::string::npos)
                break;
            start = semi + 1;
        }
    }
    for (const auto& [k, v] : *own)
        if (k != "inherits")
            out[k] = v;
    chain.pop_back();
    return out;
}

/// The profile's keys: a flat file as it is; in a bundle, the section named after '#' or the
/// only concrete (not *abstract*) section of the type.
Section select_profile(const IniFile& ini, const std::string& type, const std::string& pick,
                       std::string& name) {
    std::vector<std::string> concrete;
    for (const auto& [sec, keys] : ini.sections) {
        if (sec.rfind(type + ":", 0) != 0)
            continue;
        std::string n = sec.substr(type.size() + 1);
        if (!(n.size() >= 2 && n.front() == '*' && n.back() == '*'))
            concrete.push_back(n);
    }
    if (!pick.empty()) {
        std::vector<std::string> chain;
        name = pick;
        return resolve_section(ini, type, pick, chain);
    }
    if (concrete.empty()) {
        if (ini.flat.empty())
            throw InputError(ini.path, "",
                             "has no " + type + " profile (no [" + type +
                                 ":NAME] section and no settings outside sections)");
        name = std::filesystem::path(ini.path).stem().string();
        return ini.flat;
    }
    if (concrete.size() > 1) {
        std::string list;
        for (std::size_t i = 0; i < concrete.size() && i < 8; ++i)
            list += (i ? ", " : "") + concrete[i];
        throw InputError(ini.path, "",
                         "holds " + std::to_string(concrete.size()) + " " + type + " profiles (" +
                             list + (concrete.size() > 8 ? ", ..." : "") + "): pick one with " +
                             ini.path + "#NAME");
    }
    std::vector<std::string> chain;
    name = concrete.front();
    return resolve_section(ini, type, concrete.front(), chain);
}

/// PrusaSlicer writes per-extruder and normal/silent values as comma lists: the first.
std::optional<double> number(const Section& s, const std::string& key, const std::string& path) {
    auto it = s.find(key);
    if (it == s.end() || trim(it->second).empty())
        return std::nullopt;
    std::string v = trim(it->second.substr(0, it->second.find(',')));
    if (!v.empty() && v.back() == '%')
        throw InputError(path, key, "a percentage (" + v + ") where pdwcam needs a value");
    char* end = nullptr;
    double d = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !std::isfinite(d))
        throw InputError(path, key, "expected a number, got \"" + it->second + "\"");
    return d;
}

std::string text_of(const Section& s, const std::string& key) {
    auto it = s.find(key);
    return it == s.end() ? std::string() : it->second;
}

// ---- start / end G-code -------------------------------------------------------------------

/// PrusaSlicer placeholders pdwcam fills, and the pdwcam placeholder each becomes.
const std::map<std::string, std::string>& fillable() {
    static const std::map<std::string, std::string> m = {
        {"printer_model", "printer_model"},
        {"nozzle_diameter", "nozzle_diameter_mm"},
        {"filament_diameter", "filament_diameter_mm"},
        {"first_layer_temperature", "nozzle_temp_c"},
        {"temperature", "nozzle_temp_c"},
        {"first_layer_bed_temperature", "bed_temp_c"},
        {"bed_temperature", "bed_temp_c"},
        {"max_print_height", "max_height_mm"},
    };
    return m;
}

std::string fillable_list() {
    std::string s;
    for (const auto& [k, v] : fillable())
        s += (s.empty() ? "" : ", ") + k;
    return s;
}

bool is_ident(const std::string& s) {
    if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0])))
        return false;
    return std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    });
}

/// "first_layer_temperature[0]", "[temperature_0]" style indices stripped: the bare key, or
/// empty when `body` is not a plain (indexed) placeholder.
std::string placeholder_key(std::string body) {
    body = trim(body);
    std::size_t br = body.find('[');
    if (br != std::string::npos) {
        if (body.back() != ']')
            return "";
        std::string idx = trim(body.substr(br + 1, body.size() - br - 2));
        if (!(idx == "initial_tool" || idx == "current_extruder" ||
              (!idx.empty() && std::all_of(idx.begin(), idx.end(), [](char c) {
                  return std::isdigit(static_cast<unsigned char>(c));
              }))))
            return "";
        body = trim(body.substr(0, br));
    }
    if (!is_ident(body))
        return "";
    // Legacy "[temperature_0]".
    std::size_t us = body.rfind('_');
    if (us != std::string::npos && us + 1 < body.size() &&
        std::all_of(body.begin() + static_cast<long>(us) + 1, body.end(),
                    [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }) &&
        fillable().count(body.substr(0, us)))
        body = body.substr(0, us);
    return body;
}

/// The print's extent (PrusaSlicer's first_layer_print_min/max, indexed 0 for x, 1 for y) as
/// pdwcam's placeholders; empty for anything else.
std::string print_extent(const std::string& body) {
    static const std::map<std::string, std::string> m = {
        {"first_layer_print_min[0]", "print_min_x_mm"},
        {"first_layer_print_min[1]", "print_min_y_mm"},
        {"first_layer_print_max[0]", "print_max_x_mm"},
        {"first_layer_print_max[1]", "print_max_y_mm"},
    };
    std::string b;
    for (char c : body)
        if (c != ' ')
            b += c;
    auto it = m.find(b);
    return it == m.end() ? "" : it->second;
}

/// One G-code value of the profile as pdwcam template lines. A placeholder naming another
/// key of the profile itself (machine_max_acceleration_travel...) becomes its value.
std::vector<std::string> convert_gcode(const std::string& value, const std::string& key,
                                       const std::string& path, const std::string& embedded_hint,
                                       const Section& profile) {
    std::vector<std::string> lines;
    int n = 0;
    for (const std::string& line : split_lines(value)) {
        ++n;
        const std::string where = key + " line " + std::to_string(n);
        std::string out;
        for (std::size_t i = 0; i < line.size(); ++i) {
            const char c = line[i];
            if (c != '[' && c != '{') {
                out += c;
                continue;
            }
            const char close = c == '[' ? ']' : '}';
            std::size_t end = line.find(close, i + 1);
            if (c == '[' && end == std::string::npos) {
                out += c;
                continue;
            }
            if (end == std::string::npos)
                throw InputError(path, where, "an unterminated { in: " + line);
            std::string body = line.substr(i + 1, end - i - 1);
            if (std::string ext = print_extent(body); !ext.empty()) {
                out += "{" + ext + "}";
                i = end;
                continue;
            }
            std::string k = placeholder_key(body);
            if (c == '[' && k.empty()) { // "[" in a comment, not a placeholder
                out += c;
                continue;
            }
            if (k.empty())
                throw InputError(path, where,
                                 "uses the PrusaSlicer macro {" + body +
                                     "}, which pdwcam cannot evaluate: replace it by the value "
                                     "it gives for your print" +
                                     embedded_hint);
            auto f = fillable().find(k);
            if (f == fillable().end() && profile.count(k) && k.find("gcode") == std::string::npos &&
                !trim(profile.at(k)).empty()) {
                const std::string& v = profile.at(k);
                out += trim(v.substr(0, v.find(',')));
                i = end;
                continue;
            }
            if (f == fillable().end())
                throw InputError(path, where,
                                 "uses the placeholder " + std::string(1, c) + body +
                                     std::string(1, close) +
                                     ", which pdwcam cannot fill (it fills " + fillable_list() +
                                     "): replace it by a value or remove it" + embedded_hint);
            out += "{" + f->second + "}";
            i = end;
        }
        lines.push_back(out);
    }
    while (!lines.empty() && trim(lines.back()).empty())
        lines.pop_back();
    return lines;
}

/// Where a start or end G-code takes the head: each absolute X/Y/Z it moves to, and the
/// extent of its extruding moves.
struct Reach {
    double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300, z_max = -1e300;
    double px_min = 1e300, px_max = -1e300, py_min = 1e300, py_max = -1e300; ///< extruding
    std::optional<double> x, y, z;                                           ///< last position
};

/// `home`: where G28 leaves the head, taken as the bed's front left corner (Prusa's printers
/// home there or just in front of it).
void scan_moves(const std::vector<std::string>& lines, Reach& r, std::pair<double, double> home) {
    bool relative = false, rel_e = false;
    double e = 0;
    for (const std::string& raw : lines) {
        std::string l = raw.substr(0, raw.find(';'));
        std::istringstream words(l);
        std::string cmd, w;
        words >> cmd;
        for (char& ch : cmd)
            ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
        if (cmd == "G90")
            relative = false;
        else if (cmd == "G91")
            relative = true;
        else if (cmd == "M83")
            rel_e = true;
        else if (cmd == "M82")
            rel_e = false;
        if (cmd == "G28") {
            r.x = home.first;
            r.y = home.second;
            continue;
        }
        if (cmd == "G92") {
            while (words >> w)
                if (!w.empty() && (w[0] == 'E' || w[0] == 'e'))
                    e = std::strtod(w.c_str() + 1, nullptr);
            continue;
        }
        if (!(cmd == "G0" || cmd == "G1") || relative)
            continue;
        std::optional<double> nx, ny, nz, ne;
        while (words >> w) {
            if (w.size() < 2 || w.find('{') != std::string::npos)
                continue;
            char* end = nullptr;
            double v = std::strtod(w.c_str() + 1, &end);
            if (*end != '\0' || !std::isfinite(v))
                continue;
            switch (std::toupper(static_cast<unsigned char>(w[0]))) {
            case 'X':
                nx = v;
                break;
            case 'Y':
                ny = v;
                break;
            case 'Z':
                nz = v;
                break;
            case 'E':
                ne = v;
                break;
            default:
                break;
            }
        }
        bool extruding = false;
        if (ne) {
            extruding = rel_e ? *ne > 0 : *ne > e;
            e = rel_e ? e : *ne;
        }
        if (extruding && (nx || ny) && r.x && r.y) {
            r.px_min = std::min({r.px_min, *r.x, nx.value_or(*r.x)});
            r.px_max = std::max({r.px_max, *r.x, nx.value_or(*r.x)});
            r.py_min = std::min({r.py_min, *r.y, ny.value_or(*r.y)});
            r.py_max = std::max({r.py_max, *r.y, ny.value_or(*r.y)});
        }
        if (nx) {
            r.x = nx;
            r.x_min = std::min(r.x_min, *nx);
            r.x_max = std::max(r.x_max, *nx);
        }
        if (ny) {
            r.y = ny;
            r.y_min = std::min(r.y_min, *ny);
            r.y_max = std::max(r.y_max, *ny);
        }
        if (nz) {
            r.z = nz;
            r.z_max = std::max(r.z_max, *nz);
        }
    }
}

json printer_json(const Section& s, const std::string& name, const std::string& path) {
    auto need = [&](const std::string& key) {
        auto v = number(s, key, path);
        if (!v)
            throw InputError(path, key,
                             "is missing: pdwcam needs it from a printer profile (export the "
                             "profile from PrusaSlicer so that it holds every value)");
        return *v;
    };
    auto opt = [&](const std::string& key, double fallback) {
        return number(s, key, path).value_or(fallback);
    };
    const std::string model = trim(text_of(s, "printer_model"));
    // The embedded preset for the same model, for what a PrusaSlicer profile does not hold.
    const std::string base_name = PresetLibrary::printer_for_model(model);
    std::optional<Printer> base;
    if (!base_name.empty())
        base = PresetLibrary::printer_by_name_or_file(base_name);
    const std::string hint = base ? " (or use the embedded preset " + base_name +
                                        ", made for the printer model " + model + ")"
                                  : "";

    // bed_shape = 0x0,250x0,250x210,0x210: its bounding box, which must be the shape.
    const std::string shape = text_of(s, "bed_shape");
    if (shape.empty())
        throw InputError(path, "bed_shape", "is missing");
    std::vector<std::pair<double, double>> pts;
    std::istringstream ps(shape);
    std::string p;
    while (std::getline(ps, p, ',')) {
        std::size_t x = p.find('x');
        char* e1 = nullptr;
        char* e2 = nullptr;
        std::string a = trim(p.substr(0, x)),
                    b = x == std::string::npos ? "" : trim(p.substr(x + 1));
        double px = std::strtod(a.c_str(), &e1), py = std::strtod(b.c_str(), &e2);
        if (x == std::string::npos || a.empty() || b.empty() || *e1 || *e2)
            throw InputError(path, "bed_shape",
                             "expected points \"XxY,XxY,...\", got \"" + shape + "\"");
        pts.emplace_back(px, py);
    }
    double bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;
    for (auto [x, y] : pts) {
        bx0 = std::min(bx0, x);
        bx1 = std::max(bx1, x);
        by0 = std::min(by0, y);
        by1 = std::max(by1, y);
    }
    bool rect =
        pts.size() == 4 && std::all_of(pts.begin(), pts.end(), [&](auto q) {
            return (q.first == bx0 || q.first == bx1) && (q.second == by0 || q.second == by1);
        });
    if (!rect || !(bx1 > bx0 && by1 > by0))
        throw InputError(path, "bed_shape",
                         "\"" + shape + "\" is not a rectangle: pdwcam prints on rectangular beds");

    const double height = need("max_print_height");
    json j;
    j["kind"] = "printer";
    j["name"] = name;
    j["description"] = "imported from the PrusaSlicer profile " + path;
    j["model"] = model;
    j["nozzle_diameter_mm"] = need("nozzle_diameter");
    j["filament_diameter_mm"] = 1.75;
    j["bed_mm"] = {{"x", {bx0, bx1}}, {"y", {by0, by1}}};
    j["max_height_mm"] = height;
    j["max_feed_mm_per_s"] = {{"x", need("machine_max_feedrate_x")},
                              {"y", need("machine_max_feedrate_y")},
                              {"z", need("machine_max_feedrate_z")},
                              {"e", need("machine_max_feedrate_e")}};
    j["max_acceleration_mm_per_s2"] = {{"x", need("machine_max_acceleration_x")},
                                       {"y", need("machine_max_acceleration_y")},
                                       {"z", need("machine_max_acceleration_z")},
                                       {"e", need("machine_max_acceleration_e")}};
    const double extruding = need("machine_max_acceleration_extruding");
    double travel = opt("machine_max_acceleration_travel", 0);
    j["acceleration_mm_per_s2"] = {
        {"extruding", extruding},
        {"retract", need("machine_max_acceleration_retracting")},
        {"travel", travel > 0 ? travel : extruding}}; // 0: PrusaSlicer uses the extruding value
    j["jerk_mm_per_s"] = {{"x", need("machine_max_jerk_x")},
                          {"y", need("machine_max_jerk_y")},
                          {"z", need("machine_max_jerk_z")},
                          {"e", need("machine_max_jerk_e")}};
    // Not in a PrusaSlicer profile: from the embedded preset of the same model, else common
    // Prusa values (Buddy firmware's 170 C cold-extrusion limit, MK3's 175).
    const bool mk3 = model.rfind("MK3", 0) == 0 || model.rfind("MK2", 0) == 0;
    j["min_extrusion_temp_c"] = base ? base->min_extrusion_temp_c : mk3 ? 175.0 : 170.0;
    j["max_nozzle_temp_c"] = base ? base->max_nozzle_temp_c : 285.0;
    j["max_bed_temp_c"] = base ? base->max_bed_temp_c : 110.0;
    if (base) {
        j["nozzle_tip_diameter_mm"] = base->nozzle_tip_diameter_mm;
        j["nozzle_cone_half_angle_deg"] = base->nozzle_cone_half_angle_deg;
    }
    std::vector<std::string> start =
        convert_gcode(text_of(s, "start_gcode"), "start_gcode", path, hint, s);
    std::vector<std::string> end =
        convert_gcode(text_of(s, "end_gcode"), "end_gcode", path, hint, s);
    // The firmware's travel limits are not in the profile: the bed, and wherever the profile's
    // own start and end G-code take the head (the printer reaches those, or its owner would
    // not run them).
    Reach rs, re;
    scan_moves(start, rs, {bx0, by0});
    scan_moves(end, re, {bx0, by0});
    j["travel_limits_mm"] = {
        {"x", {std::min({bx0, rs.x_min, re.x_min}), std::max({bx1, rs.x_max, re.x_max})}},
        {"y", {std::min({by0, rs.y_min, re.y_min}), std::max({by1, rs.y_max, re.y_max})}},
        {"z", {0.0, std::max({height, rs.z_max, re.z_max})}}};
    if (rs.px_min <= rs.px_max) { // the intro line's centre line, widened by its bead
        const double w = j["nozzle_diameter_mm"].get<double>();
        j["purge_area_mm"] = {{"x", {rs.px_min - w, rs.px_max + w}},
                              {"y", {rs.py_min - w, rs.py_max + w}}};
    }
    j["position_after_start_mm"] = {rs.x.value_or(0), rs.y.value_or(0), rs.z.value_or(0.2)};
    j["start_gcode"] = start;
    j["end_gcode"] = end;
    return j;
}

json material_json(const Section& s, const std::string& name, const std::string& path) {
    auto first = [&](const std::string& a, const std::string& b) -> std::optional<double> {
        auto v = number(s, a, path);
        return v ? v : number(s, b, path);
    };
    auto nozzle = first("first_layer_temperature", "temperature");
    auto bed = first("first_layer_bed_temperature", "bed_temperature");
    if (!nozzle)
        throw InputError(path, "temperature",
                         "is missing: a filament profile states its nozzle temperature");
    json j;
    j["kind"] = "material";
    j["name"] = name;
    j["description"] = "imported from the PrusaSlicer profile " + path;
    j["nozzle_temp_c"] = *nozzle;
    j["bed_temp_c"] = bed.value_or(60);
    if (auto d = number(s, "filament_density", path); d && *d > 0)
        j["density_g_per_cm3"] = *d;
    else
        j["density_g_per_cm3"] = 1.24;
    // 0 means "no limit" in PrusaSlicer: pdwcam keeps its default then.
    if (auto f = number(s, "filament_max_volumetric_speed", path); f && *f > 0)
        j["max_volumetric_flow_mm3_per_s"] = *f;
    return j;
}

} // namespace

bool is_prusa_ini(const std::string& spec) {
    std::string path = spec.substr(0, spec.find('#'));
    return path.size() > 4 && path.compare(path.size() - 4, 4, ".ini") == 0;
}

json prusa_ini_preset(const std::string& spec, const std::string& kind, const std::string& file,
                      const std::string& pointer) {
    const std::size_t hash = spec.find('#');
    const std::string path = spec.substr(0, hash);
    const std::string pick = hash == std::string::npos ? "" : spec.substr(hash + 1);
    if (kind != "printer" && kind != "material")
        throw InputError(file, pointer,
                         "a PrusaSlicer .ini holds printer and filament profiles, not a " + kind +
                             " preset (" + path + ")");
    IniFile ini = read_ini(path, file, pointer);
    const std::string type = kind == "printer" ? "printer" : "filament";
    std::string name;
    Section s = select_profile(ini, type, pick, name);
    return kind == "printer" ? printer_json(s, name, path) : material_json(s, name, path);
}

} // namespace pdw::presets

// Sweep JSON -> Sweep structs; variant expansion (JSON pointer edits of the base design).
#include "batch/sweep.hpp"

#include "core/atomic_file.hpp"
#include "core/json_reader.hpp"
#include "core/text.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace pdw::batch {

using nlohmann::json;

namespace {

std::string label_of(const json& v) {
    if (v.is_number())
        return format_fixed(v.get<double>(), 4);
    if (v.is_string())
        return v.get<std::string>();
    if (v.is_boolean())
        return v.get<bool>() ? "yes" : "no";
    if (v.is_array()) {
        std::string s;
        for (const auto& e : v)
            s += (s.empty() ? "" : "-") + label_of(e);
        return s;
    }
    return "x";
}

std::string default_name(const std::string& pointer) {
    std::string last = pointer.substr(pointer.find_last_of('/') + 1);
    for (const char* suffix : {"_mm", "_deg", "_mm_per_min", "_c"})
        if (last.size() > std::strlen(suffix) &&
            last.compare(last.size() - std::strlen(suffix), std::strlen(suffix), suffix) == 0)
            last.resize(last.size() - std::strlen(suffix));
    return last;
}

/// All assignments of `codes` to a rows x columns cell, as arrays of rows (top row first).
std::vector<json> all_cells(int columns, int rows, const std::vector<std::string>& codes) {
    std::vector<json> out;
    std::size_t n = static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows);
    std::size_t total = 1;
    for (std::size_t i = 0; i < n; ++i)
        total *= codes.size();
    for (std::size_t k = 0; k < total; ++k) {
        json cell = json::array();
        std::size_t rest = k;
        std::vector<std::string> flat(n);
        for (std::size_t i = n; i-- > 0;) {
            flat[i] = codes[rest % codes.size()];
            rest /= codes.size();
        }
        for (int j = 0; j < rows; ++j) {
            json row = json::array();
            for (int i = 0; i < columns; ++i)
                row.push_back(flat[static_cast<std::size_t>(j) * static_cast<std::size_t>(columns) +
                                   static_cast<std::size_t>(i)]);
            cell.push_back(row);
        }
        out.push_back(cell);
    }
    return out;
}

} // namespace

Parameter parse_parameter(JsonObject o, bool allow_cells) {
    Parameter p;
    p.json_path = o.pointer();
    p.pointer = o.string("path");
    if (p.pointer.empty() || p.pointer[0] != '/')
        o.fail("path", "expected a JSON pointer into the design, such as \"/patterns/0/pitch_mm\"");
    p.name = o.string("name", default_name(p.pointer));
    for (char c : p.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
            o.fail("name", "may contain only letters, digits, '_' and '-'");
    if (!allow_cells && o.has("all_cell_combinations"))
        o.fail("all_cell_combinations",
               "not here: the cell assignment is what `pdwcam inverse` searches (its \"cell\")");
    int kinds = o.has("values") + o.has("range") + o.has("all_cell_combinations");
    if (kinds != 1)
        throw InputError(o.file(), o.pointer(),
                         "a parameter has exactly one of \"values\", \"range\" or "
                         "\"all_cell_combinations\"");
    std::vector<json> values;
    if (o.has("values")) {
        const json& v = o.array("values");
        for (const auto& e : v)
            values.push_back(e);
    } else if (o.has("range")) {
        JsonObject r = o.object("range");
        double from = r.number("from"), to = r.number("to"), step = r.positive("step");
        r.finish();
        for (int i = 0; from + i * step <= to + 1e-9 * std::max(1.0, std::abs(to)); ++i) {
            if (i > 100000)
                o.fail("range", "more than 100000 values");
            double v = from + i * step;
            values.push_back(std::round(v * 1e9) / 1e9);
        }
    } else {
        JsonObject c = o.object("all_cell_combinations");
        Vec2 size = c.vec2("size");
        int cols = static_cast<int>(size.x), rows = static_cast<int>(size.y);
        if (cols < 1 || rows < 1 || cols * rows > 12 || cols != size.x || rows != size.y)
            c.fail("size", "expected [columns, rows], at most 12 crossings in all");
        std::vector<std::string> codes = {"F", "S"};
        if (c.has("codes")) {
            codes.clear();
            for (const auto& e : c.array("codes")) {
                if (!e.is_string())
                    c.fail("codes", "expected connection codes such as \"F\", \"S\", \"H\", \"V\"");
                codes.push_back(e.get<std::string>());
            }
        }
        c.finish();
        values = all_cells(cols, rows, codes);
    }
    if (values.empty())
        throw InputError(o.file(), o.pointer(),
                         "the parameter has no values (an empty list or range)");
    for (const auto& v : values) {
        p.values_json.push_back(v.dump());
        p.labels.push_back(label_of(v));
    }
    o.finish();
    return p;
}

namespace {

void set_pointer(json& doc, const std::string& pointer, const json& value) {
    doc[json::json_pointer(pointer)] = value;
}

} // namespace

std::string sd_card_name(const std::string& wanted, std::size_t max_len) {
    std::string s;
    for (char c : wanted) {
        bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
        s += ok ? c : '_';
    }
    if (s.size() <= max_len)
        return s;
    // FNV-1a of the full name keeps cut names distinct and stable.
    std::uint32_t h = 2166136261u;
    for (char c : wanted)
        h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
    char tag[10];
    std::snprintf(tag, sizeof tag, "~%06x", h & 0xffffff);
    return s.substr(0, max_len - 7) + tag;
}

std::string read_base(JsonObject& o, const std::string& base_dir, std::string& base_file) {
    const json& base = o.raw("base");
    json base_doc;
    if (base.is_string()) {
        std::filesystem::path p(base.get<std::string>());
        if (p.is_relative() && !base_dir.empty())
            p = std::filesystem::path(base_dir) / p;
        base_file = p.lexically_normal().string();
        try {
            base_doc = parse_json_text(read_file(base_file), base_file);
        } catch (const IoError& e) {
            o.fail("base", e.what());
        }
    } else if (base.is_object()) {
        base_doc = base;
        base_file = o.file();
    } else {
        o.fail("base", "expected a design file path or an inline design object");
    }
    // Relative preset paths in the base design stay relative to the base design's folder.
    return base_doc.dump();
}

std::string apply_values(const std::string& base_json, const std::vector<Parameter>& parameters,
                         const std::vector<std::size_t>& pick, const std::string& sweep_file,
                         std::string* error) {
    json doc = json::parse(base_json);
    for (std::size_t i = 0; i < parameters.size(); ++i) {
        const Parameter& p = parameters[i];
        try {
            set_pointer(doc, p.pointer, json::parse(p.values_json[pick[i]]));
        } catch (const json::exception&) {
            if (error && error->empty())
                *error = sweep_file + ": " + p.json_path + ": path \"" + p.pointer +
                         "\" does not exist in the base design";
        }
    }
    return doc.dump();
}

Sweep parse_sweep(const std::string& text, const std::string& file) {
    json doc = parse_json_text(text, file);
    JsonObject o(doc, file, "");
    Sweep s;
    s.file = file;
    int version = o.integer("pdwcam_sweep", 1, 1000);
    if (version != 1)
        o.fail("pdwcam_sweep",
               "sweep format version " + std::to_string(version) + " is not supported (1 is)");
    s.base_dir = std::filesystem::path(file).parent_path().string();
    std::string stem = std::filesystem::path(file).stem().string();
    s.name = o.string("name", stem.empty() ? "sweep" : stem);
    s.base_json = read_base(o, s.base_dir, s.base_file);
    const json& params = o.array("parameters");
    for (std::size_t i = 0; i < params.size(); ++i)
        s.parameters.push_back(
            parse_parameter(JsonObject(params[i], file, "/parameters/" + std::to_string(i)), true));
    if (o.has("plates")) {
        JsonObject pl = o.object("plates");
        s.plate_spacing_mm = pl.in_range("spacing_mm", 6, 0, 100);
        pl.finish();
    }
    o.finish();
    return s;
}

Sweep load_sweep(const std::string& path) {
    return parse_sweep(read_file(path), path);
}

std::vector<std::size_t> combination(const std::vector<Parameter>& parameters, std::size_t index) {
    std::vector<std::size_t> pick(parameters.size());
    for (std::size_t i = parameters.size(); i-- > 0;) {
        pick[i] = index % parameters[i].values_json.size();
        index /= parameters[i].values_json.size();
    }
    return pick;
}

std::vector<Variant> expand(const Sweep& s) {
    std::vector<Variant> out;
    std::size_t total = 1;
    for (const auto& p : s.parameters)
        total *= p.values_json.size();
    if (total > 1000000)
        throw InputError(s.file, "/parameters",
                         "the sweep has " + std::to_string(total) +
                             " variants; at most 1000000 are supported");
    for (std::size_t k = 0; k < total; ++k) {
        Variant v;
        v.index = k;
        std::string name = s.name;
        const std::vector<std::size_t> pick = combination(s.parameters, k);
        for (std::size_t i = 0; i < s.parameters.size(); ++i) {
            v.labels.push_back(s.parameters[i].labels[pick[i]]);
            name += "_" + s.parameters[i].name + v.labels.back();
        }
        json doc = json::parse(apply_values(s.base_json, s.parameters, pick, s.file, &v.error));
        doc["name"] = name;
        v.name = sd_card_name(name, 46);
        v.design_json = doc.dump(2);
        out.push_back(std::move(v));
    }
    return out;
}

} // namespace pdw::batch

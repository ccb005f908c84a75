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

Parameter parse_parameter(JsonObject o) {
    Parameter p;
    p.json_path = o.pointer();
    p.pointer = o.string("path");
    if (p.pointer.empty() || p.pointer[0] != '/')
        o.fail("path", "expected a JSON pointer into the design, such as \"/patterns/0/pitch_mm\"");
    p.name = o.string("name", default_name(p.pointer));
    for (char c : p.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
            o.fail("name", "may contain only letters, digits, '_' and '-'");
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
    const json& base = o.raw("base");
    json base_doc;
    if (base.is_string()) {
        std::filesystem::path p(base.get<std::string>());
        if (p.is_relative() && !s.base_dir.empty())
            p = std::filesystem::path(s.base_dir) / p;
        s.base_file = p.lexically_normal().string();
        try {
            base_doc = parse_json_text(read_file(s.base_file), s.base_file);
        } catch (const IoError& e) {
            o.fail("base", e.what());
        }
    } else if (base.is_object()) {
        base_doc = base;
        s.base_file = file;
    } else {
        o.fail("base", "expected a design file path or an inline design object");
    }
    // Relative preset paths in the base design stay relative to the base design's folder.
    s.base_json = base_doc.dump();
    const json& params = o.array("parameters");
    for (std::size_t i = 0; i < params.size(); ++i)
        s.parameters.push_back(
            parse_parameter(JsonObject(params[i], file, "/parameters/" + std::to_string(i))));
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

std::vector<Variant> expand(const Sweep& s) {
    std::vector<Variant> out;
    json base = json::parse(s.base_json);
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
        json doc = base;
        std::string name = s.name;
        std::size_t rest = k;
        std::vector<std::size_t> pick(s.parameters.size());
        for (std::size_t i = s.parameters.size(); i-- > 0;) {
            pick[i] = rest % s.parameters[i].values_json.size();
            rest /= s.parameters[i].values_json.size();
        }
        for (std::size_t i = 0; i < s.parameters.size(); ++i) {
            const Parameter& p = s.parameters[i];
            v.labels.push_back(p.labels[pick[i]]);
            name += "_" + p.name + v.labels.back();
            try {
                set_pointer(doc, p.pointer, json::parse(p.values_json[pick[i]]));
            } catch (const json::exception&) {
                v.error = s.file + ": " + p.json_path + ": path \"" + p.pointer +
                          "\" does not exist in the base design";
            }
        }
        doc["name"] = name;
        v.name = sd_card_name(name, 46);
        v.design_json = doc.dump(2);
        out.push_back(std::move(v));
    }
    return out;
}

} // namespace pdw::batch

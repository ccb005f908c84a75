// Batch manifests: BatchResult <-> JSON, and CSV. The only file of src/batch that sees JSON.
#include "batch/batch.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/json_output.hpp"
#include "core/json_reader.hpp"
#include "core/output.hpp"
#include "core/text.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace pdw::batch {

using ojson = nlohmann::ordered_json;

namespace {

ojson lint_json(const LintSummary& l) {
    ojson rules = ojson::object();
    for (const auto& [k, n] : l.rules)
        rules[k] = n;
    return {{"status", l.text()}, {"errors", l.errors}, {"warnings", l.warnings}, {"rules", rules}};
}

LintSummary lint_from(const nlohmann::json& j) {
    LintSummary l;
    l.errors = j.value("errors", 0ull);
    l.warnings = j.value("warnings", 0ull);
    if (j.contains("rules"))
        for (auto it = j["rules"].begin(); it != j["rules"].end(); ++it)
            l.rules[it.key()] = it.value().get<std::uint64_t>();
    return l;
}

} // namespace

std::string manifest_json(const BatchResult& r) {
    ojson j;
    j["pdwcam_output"] = {{"kind", "batch-manifest"}, {"version", OUTPUT_VERSION}};
    j["sweep"] = r.sweep_name;
    j["shard"] = r.shard;
    j["parameters"] = r.parameter_names;
    j["preview"] = r.preview;
    ojson vs = ojson::array();
    for (const auto& v : r.variants) {
        ojson params = ojson::object();
        for (std::size_t i = 0; i < r.parameter_names.size() && i < v.variant.labels.size(); ++i)
            params[r.parameter_names[i]] = v.variant.labels[i];
        ojson e = {{"variant", v.variant.name},
                   {"index", v.variant.index},
                   {"parameters", params},
                   {"status", v.ok ? "ok" : "error"},
                   {"file", v.file},
                   {"plate", v.plate},
                   {"print_time_s", v.print_time_s},
                   {"filament_mm", v.filament_mm},
                   {"filament_g", v.filament_g},
                   {"footprint_mm", {v.footprint.x, v.footprint.y}},
                   {"lint", lint_json(v.lint)},
                   {"input_hash", v.input_hash},
                   {"output_hash", v.output_hash}};
        if (!v.ok)
            e["error"] = v.error;
        if (r.preview && v.ok) {
            const auto& st = v.stiffness;
            if (st.available)
                e["stiffness"] = {{"unit_cell", st.unit_cell},
                                  {"E_min_N_per_mm", st.e_min},
                                  {"E_min_theta_deg", st.e_min_theta_deg},
                                  {"E_max_N_per_mm", st.e_max},
                                  {"E_max_theta_deg", st.e_max_theta_deg},
                                  {"nu_min", st.nu_min},
                                  {"nu_max", st.nu_max},
                                  {"mechanism", st.mechanism}};
            else
                e["stiffness"] = {{"unavailable", st.unit_cell}};
        }
        vs.push_back(e);
    }
    j["variants"] = vs;
    ojson ps = ojson::array();
    for (const auto& p : r.plates)
        ps.push_back({{"file", p.file},
                      {"parts", p.parts},
                      {"print_time_s", p.print_time_s},
                      {"filament_mm", p.filament_mm},
                      {"filament_g", p.filament_g},
                      {"lint", lint_json(p.lint)}});
    j["plates"] = ps;
    scrub_negative_zero(j);
    return j.dump(2) + "\n";
}

std::string manifest_csv(const BatchResult& r) {
    std::string out = "variant,index";
    for (const auto& p : r.parameter_names)
        out += "," + csv_field(p);
    out += ",status,file,plate,print_time_s,filament_mm,filament_g,lint,error";
    if (r.preview)
        out += ",E_min_N_per_mm,E_min_theta_deg,E_max_N_per_mm,E_max_theta_deg,nu_min,nu_max,"
               "mechanism,unit_cell";
    out += "\n";
    for (const auto& v : r.variants) {
        out += csv_field(v.variant.name) + "," + std::to_string(v.variant.index);
        for (const auto& l : v.variant.labels)
            out += "," + csv_field(l);
        out += std::string(",") + (v.ok ? "ok" : "error") + "," + csv_field(v.file) + "," +
               csv_field(v.plate) + "," + format_fixed(v.print_time_s, 1) + "," +
               format_fixed(v.filament_mm, 2) + "," + format_fixed(v.filament_g, 3) + "," +
               csv_field(v.ok ? v.lint.text() : "") + "," + csv_field(v.error);
        if (r.preview) {
            const auto& st = v.stiffness;
            if (st.available)
                out += "," + format_fixed(st.e_min, 4) + "," + format_fixed(st.e_min_theta_deg, 1) +
                       "," + format_fixed(st.e_max, 4) + "," + format_fixed(st.e_max_theta_deg, 1) +
                       "," + format_fixed(st.nu_min, 4) + "," + format_fixed(st.nu_max, 4) + "," +
                       (st.mechanism ? "yes" : "no") + "," + csv_field(st.unit_cell);
            else
                out += ",,,,,,,," + csv_field(st.unit_cell);
        }
        out += "\n";
    }
    return out;
}

BatchResult read_manifest(const std::string& file, const std::string& text) {
    return merge_manifest_texts({{file, text}});
}

BatchResult merge_manifests(const std::vector<std::string>& files) {
    std::vector<std::pair<std::string, std::string>> texts;
    for (const auto& f : files)
        texts.emplace_back(f, read_file(f));
    BatchResult out = merge_manifest_texts(texts);
    out.shard = "merged";
    return out;
}

BatchResult merge_manifest_texts(const std::vector<std::pair<std::string, std::string>>& texts) {
    BatchResult out;
    bool first = true;
    for (const auto& [f, text] : texts) {
        nlohmann::json j = parse_json_text(text, f);
        if (!j.is_object() || !j.contains("variants") || !j.contains("sweep"))
            throw InputError(f, "", "not a pdwcam batch manifest (manifest.json)");
        std::string sweep = j["sweep"].get<std::string>();
        std::vector<std::string> params = j.value("parameters", std::vector<std::string>{});
        if (first) {
            out.preview = j.value("preview", false);
            out.sweep_name = sweep;
            out.parameter_names = params;
            first = false;
        } else if (sweep != out.sweep_name || params != out.parameter_names) {
            throw InputError(f, "",
                             "comes from sweep \"" + sweep + "\", not \"" + out.sweep_name + "\"");
        }
        for (const auto& e : j["variants"]) {
            VariantResult v;
            v.variant.name = e.value("variant", "");
            v.variant.index = e.value("index", 0ull);
            for (const auto& p : out.parameter_names)
                v.variant.labels.push_back(e["parameters"].value(p, ""));
            v.ok = e.value("status", "") == "ok";
            v.error = e.value("error", "");
            v.file = e.value("file", "");
            v.plate = e.value("plate", "");
            v.print_time_s = e.value("print_time_s", 0.0);
            v.filament_mm = e.value("filament_mm", 0.0);
            v.filament_g = e.value("filament_g", 0.0);
            if (e.contains("footprint_mm") && e["footprint_mm"].is_array() &&
                e["footprint_mm"].size() == 2)
                v.footprint = {e["footprint_mm"][0].get<double>(),
                               e["footprint_mm"][1].get<double>()};
            v.input_hash = e.value("input_hash", "");
            v.output_hash = e.value("output_hash", "");
            if (e.contains("lint"))
                v.lint = lint_from(e["lint"]);
            if (e.contains("stiffness")) {
                const auto& st = e["stiffness"];
                v.stiffness.available = !st.contains("unavailable");
                v.stiffness.unit_cell =
                    st.value("unit_cell", st.value("unavailable", std::string()));
                v.stiffness.e_min = st.value("E_min_N_per_mm", 0.0);
                v.stiffness.e_min_theta_deg = st.value("E_min_theta_deg", 0.0);
                v.stiffness.e_max = st.value("E_max_N_per_mm", 0.0);
                v.stiffness.e_max_theta_deg = st.value("E_max_theta_deg", 0.0);
                v.stiffness.nu_min = st.value("nu_min", 0.0);
                v.stiffness.nu_max = st.value("nu_max", 0.0);
                v.stiffness.mechanism = st.value("mechanism", false);
            }
            for (const auto& other : out.variants)
                if (other.variant.index == v.variant.index)
                    throw InputError(
                        f, "", "variant " + v.variant.name + " also appears in another manifest");
            out.variants.push_back(std::move(v));
        }
        for (const auto& p : j.value("plates", nlohmann::json::array())) {
            PlateResult pr;
            pr.file = p.value("file", "");
            pr.parts = p.value("parts", std::vector<std::string>{});
            pr.print_time_s = p.value("print_time_s", 0.0);
            pr.filament_mm = p.value("filament_mm", 0.0);
            pr.filament_g = p.value("filament_g", 0.0);
            if (p.contains("lint"))
                pr.lint = lint_from(p["lint"]);
            out.plates.push_back(std::move(pr));
        }
    }
    std::sort(out.variants.begin(), out.variants.end(),
              [](const VariantResult& a, const VariantResult& b) {
                  return a.variant.index < b.variant.index;
              });
    if (texts.size() == 1)
        out.shard = "";
    return out;
}

} // namespace pdw::batch

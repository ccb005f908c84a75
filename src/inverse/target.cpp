// Inverse-design target files -> Target (docs/inverse.md, docs/schemas/inverse-target.schema.json).
#include "core/atomic_file.hpp"
#include "core/json_reader.hpp"
#include "core/text.hpp"
#include "inverse/inverse.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace pdw::inverse {

using nlohmann::json;

std::string Term::label() const {
    std::string t = format_number(theta_deg, 2);
    switch (kind) {
    case Kind::Modulus:
        return "E(" + t + ")";
    case Kind::Poisson:
        return "nu(" + t + ")";
    case Kind::Anisotropy:
        return "anisotropy";
    case Kind::Mechanism:
        return std::string(mechanism ? "mechanism" : "no mechanism") + "(" + t + ")";
    case Kind::FiniteModulus:
        return "E(" + t + ") at " + format_number(strain * 100, 2) + " %";
    }
    return "";
}

bool Target::has_finite() const {
    for (const Term& t : terms)
        if (t.kind == Term::Kind::FiniteModulus)
            return true;
    return false;
}

namespace {

// A value with a tolerance, or bounds: `value_key` or `min_key` / `max_key`.
void read_goal(JsonObject& o, Term& t, const std::string& value_key, const std::string& min_key,
               const std::string& max_key, double default_tolerance, bool positive) {
    auto num = [&](const std::string& k) { return positive ? o.positive(k) : o.number(k); };
    if (o.has(value_key))
        t.value = num(value_key);
    if (o.has(min_key))
        t.min = num(min_key);
    if (o.has(max_key))
        t.max = num(max_key);
    if (t.value && (t.min || t.max))
        o.fail(value_key,
               "give a value or bounds (\"" + min_key + "\", \"" + max_key + "\"), not both");
    if (!t.value && !t.min && !t.max)
        throw InputError(o.file(), o.pointer(),
                         "expected \"" + value_key + "\" or \"" + min_key + "\" / \"" + max_key +
                             "\"");
    if (t.min && t.max && *t.min > *t.max)
        o.fail(max_key, "is below \"" + min_key + "\"");
    t.tolerance = o.in_range("tolerance", default_tolerance, 1e-6, positive ? 100 : 10);
    t.weight = o.in_range("weight", 1, 0, 1e6);
}

double read_theta(JsonObject& o) {
    return o.in_range("theta_deg", 0, -360, 360);
}

const json& list(JsonObject& o, const std::string& key) {
    const json& a = o.array(key);
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!a[i].is_object())
            throw InputError(o.file(), o.pointer(key) + "/" + std::to_string(i),
                             "expected an object, got " + json_type_name(a[i]));
    return a;
}

} // namespace

Target parse_target(const std::string& text, const std::string& file) {
    json doc = parse_json_text(text, file);
    JsonObject o(doc, file, "");
    Target t;
    t.file = file;
    t.text_hash = content_hash(text);
    int version = o.integer("pdwcam_inverse", 1, 1000);
    if (version != 1)
        o.fail("pdwcam_inverse",
               "target format version " + std::to_string(version) + " is not supported (1 is)");
    o.has("$schema");
    o.has("comment");
    std::string stem = std::filesystem::path(file).stem().string();
    t.name = o.string("name", stem.empty() ? "inverse" : stem);
    if (t.name.empty())
        o.fail("name", "must not be empty");
    std::string base_dir = std::filesystem::path(file).parent_path().string();
    t.base_json = batch::read_base(o, base_dir, t.base_file);

    JsonObject c = o.object("cell");
    t.columns = c.integer("columns", 1, 4);
    t.rows = c.integer("rows", 1, 4);
    if (c.has("states")) {
        const json& s = c.array("states");
        if (s.empty())
            c.fail("states", "must list at least one state");
        for (std::size_t i = 0; i < s.size(); ++i) {
            std::string ptr = c.pointer("states") + "/" + std::to_string(i);
            if (!s[i].is_string())
                throw InputError(file, ptr, "expected a state (F, S, H, V, S1 or S2)");
            std::string code = s[i].get<std::string>();
            if (code != "F" && code != "S" && code != "H" && code != "V" && code != "S1" &&
                code != "S2")
                throw InputError(file, ptr,
                                 "unknown state \"" + code +
                                     "\" (F = fused, S = sliding with either strand on top, "
                                     "H / V = the horizontal / vertical strand slides, S1 / S2 "
                                     "= the first / second strand slides)");
            t.codes.push_back(code);
        }
    } else {
        t.codes = {"F", "S"};
    }
    c.finish();

    if (o.has("parameters")) {
        const json& params = list(o, "parameters");
        for (std::size_t i = 0; i < params.size(); ++i)
            t.parameters.push_back(batch::parse_parameter(
                JsonObject(params[i], file, "/parameters/" + std::to_string(i)), false));
        std::size_t combos = 1;
        for (const auto& p : t.parameters)
            combos *= p.values_json.size();
        if (combos > 1000)
            o.fail("parameters",
                   std::to_string(combos) + " parameter combinations; at most 1000 are supported");
    }

    JsonObject ob = o.object("objectives");
    // Each list entry is one term of `kind`: its direction, then what `read` takes.
    auto terms = [&](const std::string& key, Term::Kind kind, auto read) {
        if (!ob.has(key))
            return;
        const json& a = list(ob, key);
        for (std::size_t i = 0; i < a.size(); ++i) {
            JsonObject e(a[i], file, ob.pointer(key) + "/" + std::to_string(i));
            Term term;
            term.kind = kind;
            term.json_path = e.pointer();
            if (kind == Term::Kind::FiniteModulus)
                term.strain = e.in_range("strain", 0.1, 1e-4, 0.5);
            term.theta_deg = read_theta(e);
            read(e, term);
            e.finish();
            t.terms.push_back(term);
        }
    };
    auto modulus = [](JsonObject& e, Term& term) {
        read_goal(e, term, "N_per_mm", "min_N_per_mm", "max_N_per_mm", 0.1, true);
    };
    terms("E", Term::Kind::Modulus, modulus);
    terms("nu", Term::Kind::Poisson, [](JsonObject& e, Term& term) {
        read_goal(e, term, "value", "min", "max", 0.05, false);
    });
    if (ob.has("anisotropy")) {
        JsonObject e = ob.object("anisotropy");
        Term term;
        term.kind = Term::Kind::Anisotropy;
        term.json_path = e.pointer();
        read_goal(e, term, "value", "min", "max", 0.1, true);
        if ((term.value && *term.value < 1) || (term.max && *term.max < 1))
            e.fail(term.value ? "value" : "max", "the anisotropy E max / E min is at least 1");
        e.finish();
        t.terms.push_back(term);
    }
    terms("mechanisms", Term::Kind::Mechanism, [](JsonObject& e, Term& term) {
        term.mechanism = e.boolean("mechanism", true);
        term.weight = e.in_range("weight", 1, 0, 1e6);
    });
    terms("finite_strain", Term::Kind::FiniteModulus, modulus);
    ob.finish();
    if (t.terms.empty())
        o.fail("objectives", "names no objective (E, nu, anisotropy, mechanisms, finite_strain)");
    double weights = 0;
    for (const Term& term : t.terms)
        weights += term.weight;
    if (weights <= 0)
        o.fail("objectives", "every weight is 0");

    std::string sec = o.one_of("secondary", {"channels", "print_time"}, "channels");
    t.secondary = sec == "print_time" ? Secondary::PrintTime : Secondary::Channels;
    if (o.has("search")) {
        JsonObject s = o.object("search");
        t.method = s.one_of("method", {"auto", "exhaustive", "evolutionary"}, "auto");
        t.evaluations = s.integer("evaluations", 5000, 1, 10000000);
        t.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0, 2147483647));
        t.verify = s.integer("verify", 10, 1, 1000);
        s.finish();
    }
    o.finish();
    return t;
}

Target load_target(const std::string& path) {
    return parse_target(read_file(path), path);
}

} // namespace pdw::inverse

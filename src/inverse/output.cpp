// `pdwcam inverse` outputs: the specimen design, the ranked list (JSON, which shard files also
// use and merge_shards reads back, and CSV), the polar SVG, the one-line summary.
#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "core/svg.hpp"
#include "core/text.hpp"
#include "inverse/inverse.hpp"
#include "sim/homogenize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

namespace pdw::inverse {

using nlohmann::json;

namespace {

constexpr int RESULT_FORMAT = 1;

json number_or_null(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

json cell_json(const Space& sp, const Assignment& x) {
    json rows = json::array();
    for (const auto& row : sp.cell_codes(x)) {
        json r = json::array();
        for (const auto& codes : row) {
            bool same = std::all_of(codes.begin(), codes.end(),
                                    [&](const std::string& c) { return c == codes[0]; });
            r.push_back(same ? json(codes[0]) : json(codes));
        }
        rows.push_back(r);
    }
    return rows;
}

std::string duration(double s) {
    if (s < 60)
        return format_fixed(s, 0) + " s";
    long m = std::lround(s / 60);
    return m < 60 ? std::to_string(m) + " min"
                  : std::to_string(m / 60) + " h " + std::to_string(m % 60) + " min";
}

std::string goal_text(const Term& t) {
    auto v = [&](double x) { return format_number(x, 3); };
    std::string unit =
        t.kind == Term::Kind::Modulus || t.kind == Term::Kind::FiniteModulus ? " N/mm" : "";
    if (t.kind == Term::Kind::Mechanism)
        return t.mechanism ? "E < 0.1 % of E max" : "E >= 0.1 % of E max";
    std::string tol = t.kind == Term::Kind::Poisson ? " +- " + v(t.tolerance)
                                                    : " +- " + v(100 * t.tolerance) + " %";
    if (t.value)
        return v(*t.value) + unit + tol;
    if (t.min && t.max)
        return v(*t.min) + " to " + v(*t.max) + unit;
    return (t.min ? ">= " + v(*t.min) : "<= " + v(*t.max)) + unit;
}

json candidate_json(const Target& t, const Result& r, const Candidate& c, std::size_t rank) {
    const Space& sp = r.spaces[c.param];
    json j;
    j["rank"] = rank;
    json params = json::object();
    const std::vector<std::size_t> pick = batch::combination(t.parameters, c.param);
    for (std::size_t i = 0; i < t.parameters.size(); ++i)
        params[t.parameters[i].name] = json::parse(t.parameters[i].values_json[pick[i]]);
    j["parameters"] = params;
    j["cell"] = cell_json(sp, c.member);
    j["text"] = sp.text(c.member);
    j["distance"] = number_or_null(c.distance);
    j["met"] = c.met;
    json terms = json::array();
    for (std::size_t k = 0; k < t.terms.size(); ++k)
        terms.push_back({{"term", t.terms[k].label()},
                         {"goal", goal_text(t.terms[k])},
                         {"achieved", number_or_null(achieved(t, sp, c, k))},
                         {"residual", number_or_null(c.residuals[k])}});
    j["terms"] = terms;
    j["e_min_N_per_mm"] = c.profile.e_min;
    j["e_max_N_per_mm"] = c.profile.e_max;
    j["sliding_fraction"] = c.sliding_fraction;
    j["class_size"] = c.class_size;
    if (!c.refused.empty())
        j["refused"] = single_line(c.refused);
    j["verified"] = c.verified;
    if (c.verified && c.refused.empty()) {
        j["print_time_s"] = c.print_time_s;
        j["filament_g"] = c.filament_g;
        j["channels"] = c.channels;
        json fin = json::array();
        for (std::size_t k = 0; k < c.finite.size(); ++k)
            if (t.terms[k].kind == Term::Kind::FiniteModulus)
                fin.push_back({{"term", t.terms[k].label()},
                               {"E_N_per_mm", c.finite[k].e_n_per_mm},
                               {"converged", c.finite[k].converged},
                               {"model", c.finite[k].model},
                               {"reason", single_line(c.finite[k].reason)}});
        j["finite_strain"] = fin;
    }
    // What merge_shards reads back (exact: doubles are written with 17 digits).
    json m;
    m["param"] = c.param;
    m["order"] = c.order;
    m["point"] = c.point;
    m["member"] = c.member;
    m["ok"] = c.profile.ok;
    m["reason"] = single_line(c.profile.reason);
    m["tangent"] = c.profile.ok ? json(c.profile.tangent) : json(nullptr);
    m["area_mm2"] = c.profile.area_mm2;
    m["e_min"] = c.profile.e_min;
    m["e_max"] = c.profile.e_max;
    j["state"] = m;
    return j;
}

} // namespace

std::string design_json(const Target& t, const Result& r, const Candidate& c) {
    const Space& sp = r.spaces[c.param];
    json d = json::parse(r.designs[c.param]);
    d.erase("$schema");
    d.erase("overrides");
    d.erase("connections");
    d["name"] = t.name;
    d["comment"] = "pdwcam inverse " + t.name + ": cell " + sp.text(c.member) +
                   ", distance to the target " + format_number(c.distance, 4) +
                   (c.met ? " (met)" : " (not met)");
    json& p = d["patterns"][0];
    p["connections"] = {{"cell", {{"types", cell_json(sp, c.member)}}}};
    // Keys in a stable, readable order: name and comment first.
    json out = json::object();
    for (const char* k : {"pdwcam", "name", "comment"})
        if (d.contains(k))
            out[k] = d[k];
    for (auto it = d.begin(); it != d.end(); ++it)
        if (!out.contains(it.key()))
            out[it.key()] = it.value();
    return out.dump(2) + "\n";
}

std::string ranked_json(const Target& t, const Result& r, std::size_t top) {
    json j;
    j["pdwcam_output"] = {{"kind", "inverse"}, {"version", RESULT_FORMAT}};
    j["target"] = t.name;
    j["target_hash"] = t.text_hash;
    const Summary& s = r.summary;
    j["search"] = {
        {"method", s.method},
        {"assignments", s.assignments},
        {"classes", s.classes},
        {"symmetries", s.group_order},
        {"evaluations", s.evaluations},
        {"failed", s.failed},
        {"refused", s.refused},
        {"screen_seconds", s.screen_seconds},
        {"verify_seconds", s.verify_seconds},
        {"candidates_per_second",
         s.screen_seconds > 0 ? static_cast<double>(s.evaluations) / s.screen_seconds : 0.0},
        {"threads", s.threads},
        {"shard", s.shard}};
    j["met"] = r.met();
    json list = json::array();
    for (std::size_t i = 0; i < r.ranked.size() && i < top; ++i)
        list.push_back(candidate_json(t, r, r.ranked[i], i + 1));
    j["candidates"] = list;
    json front = json::array();
    for (std::size_t i : r.pareto)
        if (i < top)
            front.push_back(i + 1);
    j["pareto_ranks"] = front;
    return j.dump(1) + "\n";
}

Result merge_shards(const Target& t, const std::vector<std::string>& texts,
                    const std::vector<std::string>& files) {
    // The spaces and designs as the unsharded run builds them.
    Result r = prepare(t);
    int count = -1;
    std::set<int> have;
    for (std::size_t f = 0; f < texts.size(); ++f) {
        json doc = parse_json_text(texts[f], files[f]);
        JsonObject o(doc, files[f], "");
        const json& tag = o.raw("pdwcam_output");
        if (!tag.is_object() || tag.value("kind", "") != "inverse" ||
            tag.value("version", 0) != RESULT_FORMAT)
            o.fail("pdwcam_output", "not a `pdwcam inverse --json` result of this version");
        if (o.string("target_hash") != t.text_hash)
            o.fail("target_hash", "this shard was run on another target file (or another "
                                  "version of " +
                                      t.file + ")");
        const json& s = o.raw("search");
        std::string shard = s.value("shard", "");
        int i = 0, n = 0;
        if (!parse_shard(shard, i, n))
            o.fail("search", "not a shard result (run with --shard i/N)");
        if (count >= 0 && n != count)
            o.fail("search", "shard " + shard + " of another split (the first file has " +
                                 std::to_string(count) + " shards)");
        count = n;
        if (!have.insert(i + 1).second) // 1-based, as the shards are named
            o.fail("search", "shard " + shard + " given twice");
        r.summary.method = s.value("method", "");
        r.summary.evaluations += s.value("evaluations", std::size_t{0});
        r.summary.failed += s.value("failed", std::size_t{0});
        r.summary.screen_seconds += s.value("screen_seconds", 0.0);
        std::size_t classes = s.value("classes", std::size_t{0});
        r.summary.classes =
            r.summary.method == "exhaustive" ? classes : r.summary.classes + classes;
        for (const json& e : o.array("candidates")) {
            const json& m = e.at("state");
            Candidate c;
            c.param = m.at("param").get<std::size_t>();
            if (c.param >= r.spaces.size())
                throw InputError(files[f], "/candidates",
                                 "a candidate of an unknown parameter "
                                 "combination");
            c.order = m.at("order").get<std::size_t>();
            c.point = m.at("point").get<int>();
            c.member = m.at("member").get<Assignment>();
            if (c.member.size() != r.spaces[c.param].sites.size())
                throw InputError(files[f], "/candidates", "a candidate of another cell size");
            c.profile.ok = m.at("ok").get<bool>();
            c.profile.reason = m.at("reason").get<std::string>();
            if (c.profile.ok)
                c.profile.tangent = m.at("tangent").get<std::array<double, 9>>();
            c.profile.area_mm2 = m.at("area_mm2").get<double>();
            c.profile.e_min = m.at("e_min").get<double>();
            c.profile.e_max = m.at("e_max").get<double>();
            c.class_size = e.at("class_size").get<std::size_t>();
            c.sliding_fraction = e.at("sliding_fraction").get<double>();
            c.refused = e.value("refused", "");
            c.labels = combination_labels(t, c.param);
            evaluate(t, r.spaces[c.param], c);
            r.ranked.push_back(std::move(c));
        }
    }
    if (count < 0 || static_cast<int>(have.size()) != count) {
        std::string missing;
        for (int i = 1; i <= std::max(count, 1); ++i)
            if (!have.count(i))
                missing += (missing.empty() ? "" : ", ") + std::to_string(i);
        throw InputError(files.empty() ? t.file : files.front(), "",
                         "shards missing: " + missing + " of " + std::to_string(count));
    }
    r.summary.shard = "";
    r.summary.threads = 1;
    rank(t, r.ranked);
    return r;
}

std::string ranked_csv(const Target& t, const Result& r, std::size_t top) {
    std::string out = "rank";
    for (const auto& p : t.parameters)
        out += "," + csv_field(p.name);
    out += ",cell,distance,met";
    for (const Term& term : t.terms)
        out += "," + csv_field(term.label()) + "," + csv_field(term.label() + " residual");
    out += ",e_min_N_per_mm,e_max_N_per_mm,sliding_fraction,verified,channels,print_time_s,"
           "filament_g\n";
    auto num = [](double v) { return std::isfinite(v) ? format_sci(v, 6) : std::string(); };
    for (std::size_t i = 0; i < r.ranked.size() && i < top; ++i) {
        const Candidate& c = r.ranked[i];
        const Space& sp = r.spaces[c.param];
        out += std::to_string(i + 1);
        for (const auto& l : c.labels)
            out += "," + csv_field(l);
        out += "," + csv_field(sp.text(c.member)) + "," + num(c.distance) + "," +
               (c.met ? "yes" : "no");
        for (std::size_t k = 0; k < t.terms.size(); ++k)
            out += "," + num(achieved(t, sp, c, k)) + "," + num(c.residuals[k]);
        out += "," + num(c.profile.e_min) + "," + num(c.profile.e_max) + "," +
               format_fixed(c.sliding_fraction, 4) + "," + (c.verified ? "yes" : "no") + "," +
               (c.verified ? std::to_string(c.channels) : "") + "," +
               (c.verified ? format_fixed(c.print_time_s, 1) : "") + "," +
               (c.verified ? format_fixed(c.filament_g, 3) : "") + "\n";
    }
    return out;
}

std::string polar_svg(const Target& t, const Result& r, std::size_t top) {
    const std::size_t n = std::min<std::size_t>({top, r.ranked.size(), 5});
    // Radial scale: log10 of E over the plotted curves and targets.
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    auto take = [&](double e) {
        if (e > 0 && std::isfinite(e)) {
            lo = std::min(lo, e);
            hi = std::max(hi, e);
        }
    };
    for (std::size_t i = 0; i < n; ++i)
        if (r.ranked[i].profile.ok) {
            take(r.ranked[i].profile.e_min);
            take(r.ranked[i].profile.e_max);
        }
    for (const Term& term : t.terms)
        if (term.kind == Term::Kind::Modulus)
            for (const std::optional<double>* v : {&term.value, &term.min, &term.max})
                if (*v)
                    take(**v);
    if (!(hi > 0)) {
        lo = 0.1;
        hi = 1;
    }
    // At most 5 decades shown, so a mechanism does not flatten everything else.
    const double dmax = std::ceil(std::log10(hi) + 1e-9);
    const double dmin = std::max(std::floor(std::log10(lo) - 1e-9), dmax - 5);
    const double R = 40; // mm of drawing for the outer ring
    auto radius = [&](double e) {
        double d = std::log10(std::max(e, std::pow(10.0, dmin)));
        return R * (d - dmin) / std::max(dmax - dmin, 1.0);
    };
    auto at = [&](double e, double theta_deg) {
        double a = theta_deg * PI / 180;
        return Vec2{radius(e) * std::cos(a), radius(e) * std::sin(a)};
    };
    SvgWriter svg(Box2{-R - 12, -R - 10 - 6.0 * static_cast<double>(n + 1), R + 12, R + 14}, 6);
    svg.title(t.name + ": target against achieved E(theta)");
    svg.text({0, R + 9}, single_line(t.name) + " - E(theta), N/mm, log scale", 3.2, "#222");
    for (double d = dmin; d <= dmax + 1e-9; d += 1) {
        std::vector<Vec2> ring;
        for (int k = 0; k <= 120; ++k)
            ring.push_back(at(std::pow(10.0, d), 3.0 * k));
        svg.polyline(ring, "#ccc", 0.15, true);
        svg.text(at(std::pow(10.0, d), 80) + Vec2{1, 0}, format_number(std::pow(10.0, d), 3), 2,
                 "#888", "start");
    }
    for (int k = 0; k < 12; ++k) {
        double a = 30.0 * k;
        svg.line({0, 0}, at(std::pow(10.0, dmax), a), "#ddd", 0.1);
        svg.text(at(std::pow(10.0, dmax), a) * 1.08 + Vec2{0, -1}, format_fixed(a, 0), 2.2, "#666");
    }
    static const char* colours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};
    for (std::size_t i = n; i-- > 0;) {
        const Candidate& c = r.ranked[i];
        if (!c.profile.ok)
            continue;
        const Space& sp = r.spaces[c.param];
        std::vector<Vec2> curve;
        for (int k = 0; k < 360; ++k) {
            double e = sim::tangent_sample(c.profile.tangent, c.profile.area_mm2,
                                           sp.source_theta(c.point, k % 180))
                           .e_n_per_mm;
            curve.push_back(at(e, k));
        }
        svg.polyline(curve, colours[i], i == 0 ? 0.5 : 0.3, true);
        svg.text({-R - 10, -R - 6 - 6.0 * static_cast<double>(i)},
                 "#" + std::to_string(i + 1) + " " + sp.text(c.member) + ": distance " +
                     format_number(c.distance, 3) + (c.met ? " (met)" : ""),
                 2.6, colours[i], "start");
    }
    // Targets: a value as a dot with its tolerance as a radial bar; bounds as bars to the edge.
    for (const Term& term : t.terms) {
        if (term.kind != Term::Kind::Modulus)
            continue;
        for (double a : {term.theta_deg, term.theta_deg + 180}) {
            if (term.value) {
                svg.line(at(*term.value / (1 + term.tolerance), a),
                         at(*term.value * (1 + term.tolerance), a), "#000", 0.6);
                svg.circle(at(*term.value, a), 0.9, "#000");
            } else {
                double from = term.min ? *term.min : std::pow(10.0, dmin);
                double to = term.max ? *term.max : std::pow(10.0, dmax);
                svg.line(at(from, a), at(to, a), "#000", 0.6);
            }
        }
    }
    svg.text({-R - 10, -R - 6 - 6.0 * static_cast<double>(n)},
             "black: the target (dot and bar: value and tolerance; bar alone: bounds)", 2.4, "#000",
             "start");
    return svg.str();
}

std::string one_line(const Target& t, const Result& r) {
    const Summary& s = r.summary;
    std::string out;
    if (r.ranked.empty())
        return t.name + ": no candidate could be evaluated";
    const Candidate& c = r.ranked.front();
    const Space& sp = r.spaces[c.param];
    out = t.name + ": " + (c.met ? "met" : "NOT met") + " by " + sp.text(c.member);
    for (std::size_t i = 0; i < t.parameters.size() && i < c.labels.size(); ++i)
        out += " " + t.parameters[i].name + "=" + c.labels[i];
    out += " (distance " + format_number(c.distance, 3) + ";";
    for (std::size_t k = 0; k < t.terms.size(); ++k) {
        double a = achieved(t, sp, c, k);
        out += " " + t.terms[k].label() + " " +
               (std::isfinite(a) ? format_number(a, 3) : std::string("?")) + " for " +
               goal_text(t.terms[k]) + (k + 1 < t.terms.size() ? "," : ")");
    }
    if (c.verified)
        out += "; " + std::to_string(c.channels) + " channels, " + duration(c.print_time_s) + ", " +
               format_fixed(c.filament_g, 2) + " g";
    out += "; " + std::to_string(s.evaluations) + " candidates (" + s.method;
    if (s.method == "exhaustive")
        out += " over " + std::to_string(s.classes) + " classes of " +
               format_number(s.assignments, 0) + " assignments";
    out += ") in " + format_fixed(s.screen_seconds, 2) + " s";
    if (s.screen_seconds > 0)
        out += ", " + format_fixed(static_cast<double>(s.evaluations) / s.screen_seconds, 0) + "/s";
    return out;
}

} // namespace pdw::inverse

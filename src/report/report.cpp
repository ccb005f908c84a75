// `pdwcam report`: the data of a design's print and predictions as JSON, embedded with three.js
// and the page's script into one HTML file.
#include "report/report.hpp"

#include "core/json_output.hpp"
#include "core/output.hpp"
#include "core/svg.hpp"
#include "core/text.hpp"
#include "gcode/estimate.hpp"
#include "report/assets.hpp"
#include "sim/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace pdw::report {

namespace {

using ojson = nlohmann::ordered_json;

std::string base64(const void* data, std::size_t n) {
    static const char* A = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const auto* p = static_cast<const unsigned char*>(data);
    std::string out;
    out.reserve((n + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < n; i += 3) {
        const unsigned v = (unsigned{p[i]} << 16) | (unsigned{p[i + 1]} << 8) | p[i + 2];
        out += A[v >> 18];
        out += A[(v >> 12) & 63];
        out += A[(v >> 6) & 63];
        out += A[v & 63];
    }
    if (i < n) {
        unsigned v = unsigned{p[i]} << 16;
        if (i + 1 < n)
            v |= unsigned{p[i + 1]} << 8;
        out += A[v >> 18];
        out += A[(v >> 12) & 63];
        out += i + 1 < n ? A[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}
template <class T> std::string base64(const std::vector<T>& v) {
    return base64(v.data(), v.size() * sizeof(T));
}

double rounded(double v, double step) {
    const double r = std::round(v / step) * step;
    return r == 0 ? 0.0 : r;
}

const EmbeddedFile& asset(std::string_view name) {
    for (const auto& f : embedded_report_assets())
        if (f.name == name)
            return f;
    throw std::logic_error("report asset missing from the build: " + std::string(name));
}

/// An embedded SVG for innerHTML: without the XML declaration.
std::string inline_svg(const std::string& svg) {
    const auto at = svg.find("<svg");
    return at == std::string::npos ? svg : svg.substr(at);
}

ojson toolpath_data(const gcode::Toolpath& tp, const presets::Printer& printer) {
    using gcode::Move;
    // Vertices: the start position, then each linear move's end; a move k runs from vertex k to
    // k + 1. Commands (fan, dwell) are not drawn.
    std::vector<float> pos;
    std::vector<std::uint8_t> roles;
    std::vector<float> times;
    std::vector<std::size_t> linear_index(tp.moves.size() + 1, 0);
    const gcode::MotionEstimate est = gcode::estimate_motion(tp.moves, tp.start_position, printer);
    auto put = [&](const Vec3& p) {
        pos.push_back(static_cast<float>(p.x));
        pos.push_back(static_cast<float>(p.y));
        pos.push_back(static_cast<float>(p.z));
    };
    put(tp.start_position);
    double t = 0;
    Box2 b = Box2::empty();
    double zmax = 0;
    for (std::size_t i = 0; i < tp.moves.size(); ++i) {
        linear_index[i] = roles.size();
        const Move& m = tp.moves[i];
        t += i < est.move_s.size() ? est.move_s[i] : 0.0;
        if (m.kind != Move::Kind::Linear)
            continue;
        put(m.to);
        roles.push_back(static_cast<std::uint8_t>(m.role));
        times.push_back(static_cast<float>(t));
        if (m.role != gcode::Role::Travel) {
            b.expand({m.to.x, m.to.y});
            zmax = std::max(zmax, m.to.z);
        }
    }
    linear_index[tp.moves.size()] = roles.size();
    if (b.x_min > b.x_max)
        b = {printer.bed_x.min, printer.bed_y.min, printer.bed_x.max, printer.bed_y.max};
    ojson j;
    j["positions"] = base64(pos);
    j["roles"] = base64(roles);
    j["times"] = base64(times);
    ojson names = ojson::array(), colours = ojson::array();
    for (gcode::Role r : {gcode::Role::BottomStrand, gcode::Role::TopStrand, gcode::Role::Channel,
                          gcode::Role::Travel}) {
        names.push_back(gcode::role_type_name(r));
        colours.push_back(gcode::role_colour(r));
    }
    j["roles_named"] = names;
    j["role_colours"] = colours;
    ojson paths = ojson::array();
    for (const auto& p : tp.paths)
        paths.push_back({{"label", single_line(p.label)},
                         {"role", gcode::role_type_name(p.role)},
                         {"first", linear_index[std::min(p.move, tp.moves.size())]},
                         {"end", linear_index[std::min(p.end, tp.moves.size())]}});
    j["paths"] = paths;
    j["bed"] = {printer.bed_x.min, printer.bed_y.min, printer.bed_x.max, printer.bed_y.max};
    j["bounds"] = {b.x_min, b.y_min, 0.0, b.x_max, b.y_max, zmax};
    j["total_time_s"] = t;
    return j;
}

ojson crossings_data(const design::StrandGraph& g, const gcode::Toolpath& tp,
                     const presets::Process& process) {
    ojson out = ojson::array();
    auto id_of = [&](int strand) { return single_line(g.strands[strand].id); };
    // Each crossing's lift-over and channel by crossing id (ids are 1 .. crossings).
    std::vector<const gcode::LiftGeometry*> lift_of(g.crossings.size() + 1, nullptr);
    std::vector<const gcode::ChannelGeometry*> channel_of(g.crossings.size() + 1, nullptr);
    for (const auto& l : tp.lifts)
        if (l.crossing_id > 0 && static_cast<std::size_t>(l.crossing_id) < lift_of.size())
            lift_of[static_cast<std::size_t>(l.crossing_id)] = &l;
    for (const auto& ch : tp.channels)
        if (ch.crossing_id > 0 && static_cast<std::size_t>(ch.crossing_id) < channel_of.size())
            channel_of[static_cast<std::size_t>(ch.crossing_id)] = &ch;
    for (const auto& c : g.crossings) {
        const bool sliding = c.type == design::ConnectionType::Sliding;
        const Vec2 bed = tp.placement.to_bed(c.pos);
        ojson o;
        o["id"] = c.id;
        o["type"] = design::to_string(c.type);
        o["strands"] = {id_of(c.strand[0]), id_of(c.strand[1])};
        o["angle_deg"] = rounded(c.angle_deg, 1e-2);
        o["at_mm"] = {rounded(c.pos.x, 1e-3), rounded(c.pos.y, 1e-3)};
        o["bed_mm"] = {rounded(bed.x, 1e-3), rounded(bed.y, 1e-3)};
        if (sliding) {
            o["slider"] = id_of(c.sliding_strand());
            o["bottom"] = id_of(c.bottom_strand());
        }
        o["rule"] = single_line(c.rule);
        double top = process.bed_nozzle_z();
        const gcode::LiftGeometry* lift = lift_of[static_cast<std::size_t>(c.id)];
        if (lift) {
            o["lift"] = {
                {"nozzle_z_mm", lift->nozzle_z_mm},
                {"gap_mm", lift->nozzle_z_mm - process.strand_height_mm - lift->bottom_top_z_mm},
                {"hold_half_mm", lift->hold_half_mm}};
            top = std::max(top, lift->nozzle_z_mm);
        }
        if (const gcode::ChannelGeometry* ch = channel_of[static_cast<std::size_t>(c.id)]) {
            ojson cj = {{"height_mm", ch->height_mm},
                        {"first_half_mm", ch->first_half_mm},
                        {"second_half_mm", ch->second_half_mm},
                        {"apex_z_mm", ch->apex.z}};
            if (lift) // the channel's underside at the apex over the slider's top
                cj["clearance_mm"] = lift->bottom_top_z_mm + ch->height_mm - lift->nozzle_z_mm;
            o["channel"] = cj;
            top = std::max(top, ch->apex.z);
        }
        o["top_z_mm"] = top;
        out.push_back(o);
    }
    return out;
}

ojson stats_data(const ReportInputs& in) {
    const gcode::CompileResult& c = *in.compiled;
    const gcode::LintStats& ls = c.gcode.lint.stats;
    ojson j;
    j["motion_time_s"] = c.gcode.motion_time_s;
    j["filament_mm"] = c.gcode.filament_mm;
    j["filament_g"] = c.gcode.filament_g;
    j["filament_cm3"] = c.gcode.filament_cm3;
    int fused = 0, sliding = 0;
    for (const auto& x : c.graph.crossings)
        (x.type == design::ConnectionType::Sliding ? sliding : fused)++;
    j["strands"] = c.graph.strands.size();
    j["crossings"] = c.graph.crossings.size();
    j["fused"] = fused;
    j["sliding"] = sliding;
    j["runs"] = c.toolpath.runs;
    j["channels"] = c.toolpath.channels.size();
    j["lifts"] = c.toolpath.lifts.size();
    j["max_z_mm"] = c.toolpath.max_z_mm;
    const Box2& b = c.toolpath.extrusion_bounds;
    j["bounds_mm"] = {b.x_min, b.y_min, b.x_max, b.y_max};
    j["channel_summary"] = single_line(gcode::channel_summary(c.toolpath, c.presets.process));
    j["lines"] = ls.lines;
    ojson roles = ojson::array();
    for (const auto& [name, rs] : ls.by_role)
        roles.push_back({{"role", name.empty() ? std::string("(no ;TYPE:)") : single_line(name)},
                         {"time_s", rs.time_s},
                         {"filament_mm", rs.filament_mm},
                         {"moves", rs.moves}});
    j["by_role"] = roles;
    ojson drops = ojson::array();
    for (const auto& d : c.toolpath.slider_drops)
        drops.push_back(single_line(d.strand + " between crossings " +
                                    std::to_string(d.crossing_a) + " and " +
                                    std::to_string(d.crossing_b) + ": " + d.reason));
    j["slider_drops"] = drops;
    return j;
}

ojson lint_data(const gcode::LintReport& r) {
    ojson d = ojson::array();
    for (const auto& x : r.diagnostics)
        d.push_back({{"line", x.line},
                     {"rule", x.rule},
                     {"severity", x.severity == gcode::Severity::Error ? "error" : "warning"},
                     {"message", single_line(x.message)}});
    return {{"errors", r.errors},
            {"warnings", r.warnings},
            {"printer", single_line(r.printer)},
            {"material", single_line(r.material)},
            {"diagnostics", d}};
}

ojson stiffness_one(const sim::HomogenizationResult& r, const std::string& title) {
    ojson j;
    j["strain"] = r.strain;
    j["svg"] = inline_svg(sim::homogenization_svg(r, title));
    j["one_line"] = r.converged_count() > 0 ? sim::homogenization_one_line(r)
                                            : "no direction converged: " + single_line(r.reason);
    j["mechanisms_deg"] = r.mechanisms_deg;
    ojson samples = ojson::array();
    for (const auto& s : r.samples)
        if (s.converged)
            samples.push_back({rounded(s.theta_deg, 1e-6), s.e_n_per_mm, s.nu});
    j["samples_theta_E_nu"] = samples;
    return j;
}

ojson simulation_data(const sim::SimulationResult& r) {
    const sim::SimulationScene sc = sim::simulation_scene(r);
    std::vector<float> rest, deformed;
    ojson rods = ojson::array();
    for (std::size_t i = 0; i < sc.rest.size(); ++i) {
        rods.push_back(sc.rest[i].size());
        for (std::size_t k = 0; k < sc.rest[i].size(); ++k)
            for (const auto* set : {&sc.rest, &sc.deformed}) {
                const Vec3& p = (*set)[i][k];
                auto& out = set == &sc.rest ? rest : deformed;
                out.push_back(static_cast<float>(p.x));
                out.push_back(static_cast<float>(p.y));
                out.push_back(static_cast<float>(p.z));
            }
    }
    ojson supports = ojson::array(), loads = ojson::array();
    for (const auto& s : sc.supports)
        supports.push_back(
            {{"at", {s.deformed.x, s.deformed.y, s.deformed.z}}, {"moved", s.moved}});
    for (const auto& l : sc.loads)
        loads.push_back({{"at", {l.at.x, l.at.y, l.at.z}},
                         {"force_N", {l.force_n.x, l.force_n.y, l.force_n.z}}});
    return {{"converged", r.converged},
            {"model", r.model},
            {"rods", rods},
            {"rest", base64(rest)},
            {"deformed", base64(deformed)},
            {"supports", supports},
            {"loads", loads},
            {"max_displacement_mm", r.max_displacement_mm},
            {"summary", sim::simulation_summary(r)}};
}

ojson build(const ReportInputs& in) {
    if (!in.design || !in.compiled)
        throw std::logic_error("report: a design and its compile are required");
    const design::Design& d = *in.design;
    const gcode::CompileResult& c = *in.compiled;
    ojson j;
    // The page's own data, not one of the --json outputs (docs/outputs.md): it may change with
    // the page's script, which is embedded beside it.
    j["pdwcam_report"] = OUTPUT_VERSION;
    j["design"] = {{"name", single_line(d.name)},
                   {"file", single_line(d.file)},
                   {"printer", single_line(c.presets.printer.name)},
                   {"material", single_line(c.presets.material.name)},
                   {"process", single_line(c.presets.process.name)}};
    j["gcode_file"] = single_line(in.gcode_name);
    j["process"] = {{"strand_width_mm", c.presets.process.strand_width_mm},
                    {"strand_height_mm", c.presets.process.strand_height_mm},
                    {"channel_clearance_mm", c.presets.process.channel_clearance_mm},
                    {"lift_gap_mm", c.presets.process.lift_gap_mm}};
    j["toolpath"] = toolpath_data(c.toolpath, c.presets.printer);
    j["crossings"] = crossings_data(c.graph, c.toolpath, c.presets.process);
    j["graph_svg"] = inline_svg(design::render_graph_svg(c.graph, d.name));
    ojson st = ojson::object();
    if (in.small_strain)
        st["small"] = stiffness_one(*in.small_strain, d.name);
    if (in.finite_strain)
        st["finite"] = stiffness_one(*in.finite_strain, d.name);
    if (!in.preview_note.empty())
        st["note"] = single_line(in.preview_note);
    j["stiffness"] = st;
    if (in.simulation && in.simulation->network)
        j["simulation"] = simulation_data(*in.simulation);
    else
        j["simulation"] = {
            {"note", single_line(in.simulation_note.empty() ? "the design has no simulation block"
                                                            : in.simulation_note)}};
    j["stats"] = stats_data(in);
    j["lint"] = lint_data(c.gcode.lint);
    j["generator"] = single_line(in.generator);
    scrub_negative_zero(j);
    return j;
}

/// JSON inside <script>: "</script" or "<!--" in a string would end or change the element;
/// outside strings JSON has no '<', and "\u003c" is the same string.
std::string script_safe(const std::string& json) {
    std::string out;
    out.reserve(json.size() + json.size() / 16);
    for (char ch : json)
        if (ch == '<')
            out += "\\u003c";
        else
            out += ch;
    return out;
}

} // namespace

std::string report_data_json(const ReportInputs& in) {
    return build(in).dump(1) + "\n";
}

std::string render_html(const ReportInputs& in) {
    const ojson data = build(in);
    const std::string name = xml_escape(in.design->name);
    std::string h;
    h.reserve(2 << 20);
    h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
         "<meta name=\"generator\" content=\"" +
         xml_escape(in.generator) + "\">\n<title>" + name +
         " \u2014 pdwcam report</title>\n<style>\n";
    h += asset("report-style").text;
    h += "</style>\n</head>\n<body>\n<header>\n<h1>" + name + "</h1>\n<div class=\"sub\">" +
         xml_escape(in.design->file) + " \u00b7 printer " +
         xml_escape(in.compiled->presets.printer.name) + " \u00b7 material " +
         xml_escape(in.compiled->presets.material.name) + " \u00b7 process " +
         xml_escape(in.compiled->presets.process.name) + "</div>\n";
    const auto& st = data["stats"];
    h += "<div class=\"badges\"><span>" + gcode::format_duration(in.compiled->gcode.motion_time_s) +
         "</span><span>" + format_fixed(in.compiled->gcode.filament_g, 2) + " g</span><span>" +
         std::to_string(st["crossings"].get<std::size_t>()) + " crossings (" +
         std::to_string(st["sliding"].get<int>()) + " sliding)</span><span>" +
         std::to_string(in.compiled->gcode.lint.errors) + " lint errors, " +
         std::to_string(in.compiled->gcode.lint.warnings) + " warnings</span></div>\n</header>\n";
    h += "<nav><a href=\"#toolpath\">Toolpath</a><a href=\"#graph\">Strand graph</a>"
         "<a href=\"#stiffness\">Stiffness</a><a href=\"#simulation\">Simulation</a>"
         "<a href=\"#stats\">Print statistics</a><a href=\"#lint\">Lint</a></nav>\n";
    h += "<section id=\"toolpath\">\n<h2>Toolpath in 3D</h2>\n<div class=\"controls\">"
         "<label for=\"tp-scrub\">print order</label><input type=\"range\" id=\"tp-scrub\" "
         "min=\"0\" max=\"0\" step=\"1\" value=\"0\"><span id=\"tp-scrub-label\"></span></div>\n"
         "<div class=\"controls\"><label><input type=\"checkbox\" id=\"tp-travel\" checked> "
         "travel</label><label>Z \u00d7 <select id=\"tp-z\"><option value=\"1\">1</option>"
         "<option value=\"2\">2</option><option value=\"5\" selected>5</option>"
         "<option value=\"10\">10</option></select></label><button id=\"tp-fit\" "
         "type=\"button\">fit</button><span class=\"legend\">";
    for (gcode::Role r : {gcode::Role::BottomStrand, gcode::Role::TopStrand, gcode::Role::Channel,
                          gcode::Role::Travel})
        h += std::string("<span><i style=\"background:") + gcode::role_colour(r) + "\"></i>" +
             gcode::role_type_name(r) + "</span>";
    h += "<span><b class=\"dot\" style=\"background:#1f5fbf\"></b>fused crossing</span>"
         "<span><b class=\"dot\" style=\"background:#f08000\"></b>sliding crossing</span>"
         "</span></div>\n<div class=\"view\" id=\"tp-view\"><div class=\"info\" id=\"tp-info\">"
         "</div><div class=\"hint\">drag to orbit, wheel to zoom, right-drag to pan; click a "
         "crossing</div></div>\n</section>\n";
    h += "<section id=\"graph\">\n<h2>Strand graph</h2>\n<p>Numbered crossings, fused or "
         "sliding (the arrow lies along the strand that slides). Hover for ids; click a crossing "
         "to find it in the toolpath.</p>\n<div class=\"svgbox\" id=\"graph-svg\"></div>\n"
         "</section>\n";
    h += "<section id=\"stiffness\">\n<h2>Predicted stiffness</h2>\n<div "
         "id=\"stiffness-body\"></div>\n</section>\n";
    h += "<section id=\"simulation\">\n<h2>Simulation</h2>\n<div id=\"simulation-body\"></div>\n"
         "</section>\n";
    h += "<section id=\"stats\">\n<h2>Print statistics</h2>\n<div id=\"stats-body\"></div>\n"
         "</section>\n<section id=\"lint\">\n<h2>Lint</h2>\n<div id=\"lint-body\"></div>\n"
         "</section>\n";
    h += "<footer>" + xml_escape(in.generator) +
         " \u00b7 three.js r111 (MIT licence) embedded \u00b7 this file needs no network"
         "</footer>\n";
    h += "<script type=\"application/json\" id=\"pdw-data\">" + script_safe(data.dump()) +
         "</script>\n";
    for (const char* s : {"three", "OrbitControls", "report-app"}) {
        const std::string_view text = asset(s).text;
        if (text.find("</script") != std::string_view::npos)
            throw std::logic_error(std::string("report asset ") + s + " would end its script");
        h += "<script>\n";
        h += text;
        h += "\n</script>\n";
    }
    h += "</body>\n</html>\n";
    return h;
}

} // namespace pdw::report

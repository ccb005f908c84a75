// `pdwcam show`: strands and numbered crossings with type and sliding direction.
#include "core/json_output.hpp"
#include "core/output.hpp"
#include "core/svg.hpp"
#include "core/text.hpp"
#include "design/strand_graph.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace pdw::design {

std::string render_graph_svg(const StrandGraph& g, const std::string& title) {
    Box2 b = g.bounds();
    double margin = 6;
    Box2 view{b.x_min - margin, b.y_min - margin - 10, b.x_max + margin, b.y_max + margin};
    double span = std::max(view.x_max - view.x_min, view.y_max - view.y_min);
    double scale = std::clamp(1200.0 / span, 4.0, 40.0);
    SvgWriter svg(view, scale);
    svg.title(title);
    for (const auto& s : g.strands) {
        std::string colour = s.role == StrandRole::Actuation ? "#c02060" : "#606060";
        svg.polyline(s.points, colour, 0.5, s.closed, "opacity=\"0.8\"");
    }
    double r = 0.9;
    for (const auto& c : g.crossings) {
        if (c.type == ConnectionType::Fused) {
            svg.circle(c.pos, r, "#1f5fbf");
        } else {
            svg.circle(c.pos, r, "#f08000");
            int side = c.slider;
            Vec2 t = g.strands[c.strand[side]].tangent_at(c.s[side]);
            Vec2 a = c.pos - 1.8 * t, e = c.pos + 1.8 * t;
            svg.line(a, e, "#000000", 0.25);
            Vec2 n{-t.y, t.x};
            for (Vec2 tip : {a, e}) {
                Vec2 back = tip == a ? 0.7 * t : -0.7 * t;
                svg.line(tip, tip + back + 0.4 * n, "#000000", 0.25);
                svg.line(tip, tip + back - 0.4 * n, "#000000", 0.25);
            }
        }
        svg.text(c.pos + Vec2{r * 0.8, r * 0.8}, std::to_string(c.id), 1.3, "#000000", "start");
    }
    Vec2 lg{view.x_min + 2, view.y_min + 6};
    svg.circle(lg, r, "#1f5fbf");
    svg.text(lg + Vec2{1.5, -0.45}, "fused", 1.6, "#000000", "start");
    svg.circle(lg + Vec2{14, 0}, r, "#f08000");
    svg.text(lg + Vec2{15.5, -0.45}, "sliding (arrow: the strand that slides)", 1.6, "#000000",
             "start");
    svg.text(lg + Vec2{0, -4},
             title + ": " + std::to_string(g.strands.size()) + " strands, " +
                 std::to_string(g.crossings.size()) + " crossings (design coordinates, mm)",
             1.6, "#000000", "start");
    return svg.str();
}

} // namespace pdw::design

namespace pdw::design {

std::string graph_json(const StrandGraph& graph, const std::string& design_name) {
    using ojson = nlohmann::ordered_json;
    // Positions and angles rounded as the design is written (µm, 0.01°); no -0.
    auto round_to = [](double v, double step) {
        double r = std::round(v / step) * step;
        return r == 0 ? 0.0 : r;
    };
    ojson j;
    j["pdwcam_output"] = {{"kind", "crossings"}, {"version", OUTPUT_VERSION}};
    j["design"] = design_name;
    ojson strands = ojson::array();
    for (const Strand& s : graph.strands)
        strands.push_back({{"id", s.id},
                           {"role", s.role == StrandRole::Actuation ? "actuation" : "structural"},
                           {"closed", s.closed},
                           {"length_mm", round_to(s.length, 1e-3)}});
    j["strands"] = strands;
    ojson crossings = ojson::array();
    int fused = 0, sliding = 0;
    for (const Crossing& c : graph.crossings) {
        const bool is_sliding = c.type == ConnectionType::Sliding;
        (is_sliding ? sliding : fused)++;
        ojson row;
        row["id"] = c.id;
        row["at_mm"] = {round_to(c.pos.x, 1e-3), round_to(c.pos.y, 1e-3)};
        row["angle_deg"] = round_to(c.angle_deg, 1e-2);
        row["strands"] = {graph.strands[static_cast<std::size_t>(c.strand[0])].id,
                          graph.strands[static_cast<std::size_t>(c.strand[1])].id};
        row["type"] = to_string(c.type);
        row["slider"] = is_sliding
                            ? ojson(graph.strands[static_cast<std::size_t>(c.sliding_strand())].id)
                            : ojson(nullptr);
        row["rule"] = c.rule;
        // What to write in the design to flip it (fused <-> sliding, the same slider).
        ojson ov = {{"crossing", c.id}, {"type", is_sliding ? "fused" : "sliding"}};
        if (!is_sliding)
            ov["slider"] = row["strands"][0];
        row["flip_override"] = ov;
        crossings.push_back(row);
    }
    j["counts"] = {{"strands", graph.strands.size()},
                   {"crossings", graph.crossings.size()},
                   {"fused", fused},
                   {"sliding", sliding}};
    j["crossings"] = crossings;
    scrub_negative_zero(j);
    return j.dump(2) + "\n";
}

} // namespace pdw::design

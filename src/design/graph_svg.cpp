// `pdwcam show`: strands and numbered crossings with type and sliding direction.
#include "core/json_output.hpp"
#include "core/output.hpp"
#include "core/svg.hpp"
#include "core/text.hpp"
#include "design/strand_graph.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

namespace pdw::design {

namespace {

/// Per crossing and side: the arc length to the nearest other crossing (or end) on that strand.
std::vector<std::array<double, 2>> crossing_spacing(const StrandGraph& g) {
    std::vector<std::array<double, 2>> gap(g.crossings.size(), {1e300, 1e300});
    for (std::size_t si = 0; si < g.along.size(); ++si) {
        const auto& list = g.along[si];
        const Strand& st = g.strands[si];
        for (std::size_t k = 0; k < list.size(); ++k) {
            const auto [ci, side] = list[k];
            const double s = g.crossings[ci].s[side];
            double best = st.closed ? st.length / 2 : std::min(s, st.length - s);
            if (k > 0)
                best = std::min(best, s - g.crossings[list[k - 1].first].s[list[k - 1].second]);
            if (k + 1 < list.size())
                best = std::min(best, g.crossings[list[k + 1].first].s[list[k + 1].second] - s);
            if (st.closed && list.size() > 1 && (k == 0 || k + 1 == list.size())) {
                const auto& other = k == 0 ? list.back() : list.front();
                const double wrap =
                    st.length - std::abs(s - g.crossings[other.first].s[other.second]);
                best = std::min(best, wrap);
            }
            gap[ci][side] = std::min(gap[ci][side], std::max(best, 1e-3));
        }
    }
    return gap;
}

} // namespace

std::string render_graph_svg(const StrandGraph& g, const std::string& title) {
    Box2 b = g.bounds();
    const double size = std::max({b.x_max - b.x_min, b.y_max - b.y_min, 1.0});
    // Marks, arrows and numbers scale with the crossings' spacing (the median gap along the
    // strands), so a dense grid does not merge them and a sparse one keeps them readable.
    const auto gap = crossing_spacing(g);
    std::vector<double> gaps;
    for (const auto& gg : gap)
        gaps.push_back(std::min(gg[0], gg[1]));
    double pitch = 5;
    if (!gaps.empty()) {
        std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
        pitch = std::min(gaps[gaps.size() / 2], size);
    }
    const double r = std::clamp(0.16 * pitch, 0.15, 0.9);
    const double font = std::clamp(0.28 * pitch, 0.45, 1.3);
    const double legend_font = std::clamp(0.025 * size, 1.2, 4.0);
    const double margin = std::max(6.0, 2 * font);
    bool actuation = false;
    for (const auto& st : g.strands)
        actuation = actuation || st.role == StrandRole::Actuation;
    const double legend_h = 6.5 * legend_font;
    const std::string caption = title + ": " + std::to_string(g.strands.size()) + " strands, " +
                                std::to_string(g.crossings.size()) +
                                " crossings (design coordinates)";
    const double legend_w = std::max((actuation ? 46 : 30) * legend_font,
                                     text_width(caption, legend_font) + 2 * legend_font);
    Box2 view{b.x_min - margin, b.y_min - margin - legend_h,
              std::max(b.x_max + margin, b.x_min - margin + legend_w), b.y_max + margin};
    const double span = std::max(view.x_max - view.x_min, view.y_max - view.y_min);
    SvgWriter svg(view, std::clamp(1200.0 / span, 4.0, 40.0));
    svg.title(title);
    const double strand_w = std::clamp(0.1 * pitch, 0.1, 0.5);
    for (const auto& s : g.strands) {
        const bool act = s.role == StrandRole::Actuation;
        svg.begin_group("strand " + s.id + (act ? " (actuation)" : "") + ", " +
                        format_number(s.length, 1) + " mm");
        svg.polyline(s.points, act ? "#c02060" : "#606060", strand_w, s.closed, "opacity=\"0.8\"");
        svg.end_group();
    }
    for (const auto& c : g.crossings) {
        const Strand& s0 = g.strands[c.strand[0]];
        const Strand& s1 = g.strands[c.strand[1]];
        std::string tip = "crossing " + std::to_string(c.id) + ": " + to_string(c.type) + ", " +
                          s0.id + " \u00d7 " + s1.id + ", " + format_number(c.angle_deg, 1) +
                          "\u00b0";
        if (c.type == ConnectionType::Sliding)
            tip += "; " + g.strands[c.sliding_strand()].id + " slides";
        svg.begin_group(tip, "data-crossing=\"" + std::to_string(c.id) + "\"");
        Vec2 t0 = s0.tangent_at(c.s[0]), t1 = s1.tangent_at(c.s[1]);
        if (c.type == ConnectionType::Fused) {
            svg.circle(c.pos, r, "#1f5fbf");
        } else {
            svg.circle(c.pos, r, "#f08000");
            const int side = c.slider;
            const Vec2 t = side == 0 ? t0 : t1;
            const double half = std::min(1.8, 0.3 * gap[&c - g.crossings.data()][side]);
            const double head = 0.35 * half, lw = std::clamp(0.12 * half, 0.05, 0.25);
            Vec2 a = c.pos - half * t, e = c.pos + half * t;
            svg.line(a, e, "#000000", lw);
            Vec2 n{-t.y, t.x};
            for (Vec2 tipp : {a, e}) {
                Vec2 back = tipp == a ? head * t : -head * t;
                svg.line(tipp, tipp + back + 0.6 * head * n, "#000000", lw);
                svg.line(tipp, tipp + back - 0.6 * head * n, "#000000", lw);
            }
        }
        // The number in the gap between the two strands (their bisector), clear of the arrow.
        if (dot(t0, t1) < 0)
            t1 = -1.0 * t1;
        Vec2 bis = t0 + t1;
        if (norm(bis) < 1e-9)
            bis = {1, 1};
        bis = (1.0 / norm(bis)) * bis;
        Vec2 other{-bis.y, bis.x};
        // In the wide gap between the strands (their obtuse angle's bisector) where they cross
        // at a slant; of the four gaps of a square crossing, the upper right one.
        Vec2 dir = other.x + other.y >= 0 ? other : -1.0 * other;
        if (c.angle_deg >= 80)
            for (Vec2 cand : {bis, -1.0 * bis})
                if (cand.x + cand.y > dir.x + dir.y + 1e-9)
                    dir = cand;
        const Vec2 at = c.pos + (r + 0.6 * font) * dir + Vec2{0, -0.35 * font};
        svg.text(at, std::to_string(c.id), font, "#000000", dir.x >= -0.2 ? "start" : "end");
        svg.end_group();
    }
    const double lf = legend_font;
    Vec2 lg{view.x_min + lf, view.y_min + 3.2 * lf};
    svg.circle(lg, 0.45 * lf, "#1f5fbf");
    svg.text(lg + Vec2{0.9 * lf, -0.35 * lf}, "fused", lf, "#000000", "start");
    svg.circle(lg + Vec2{5 * lf, 0}, 0.45 * lf, "#f08000");
    svg.text(lg + Vec2{5.9 * lf, -0.35 * lf}, "sliding (arrow: the strand that slides)", lf,
             "#000000", "start");
    if (actuation) {
        Vec2 p = lg + Vec2{28 * lf, 0};
        svg.line(p - Vec2{lf, 0}, p + Vec2{lf, 0}, "#c02060", 0.3 * lf);
        svg.text(p + Vec2{1.4 * lf, -0.35 * lf}, "actuation strand", lf, "#000000", "start");
    }
    svg.text(lg + Vec2{0, 1.8 * lf}, caption, lf, "#000000", "start");
    svg.scale_bar(lg + Vec2{0, -2.2 * lf}, std::min(0.3 * size, 30 * lf), 0.8 * lf);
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

#include "gcode/toolpath_svg.hpp"

#include "core/svg.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::gcode {

std::string render_toolpath_svg(const Toolpath& tp, const presets::Printer& pr,
                                const std::string& title) {
    Box2 b = tp.extrusion_bounds;
    if (b.x_min > b.x_max)
        b = {pr.bed_x.min, pr.bed_y.min, pr.bed_x.max, pr.bed_y.max};
    const double size = std::max({b.x_max - b.x_min, b.y_max - b.y_min, 1.0});
    const double f = std::clamp(0.022 * size, 1.2, 3.0); // legend font, mm
    const double m = std::max(4.0, 2 * f);
    const double col = 15 * f, legend_w = 3 * col + 13 * f, legend_h = 8.5 * f;
    Box2 view{b.x_min - m, b.y_min - m - legend_h,
              std::max(b.x_max + m, b.x_min - m + legend_w + f), b.y_max + m};
    const double span = std::max(view.x_max - view.x_min, view.y_max - view.y_min);
    SvgWriter svg(view, std::clamp(1200.0 / span, 4.0, 40.0));
    svg.title(title);
    // Travel is drawn between the first and the last extrusion only: the moves from the start
    // G-code's position and to the parking position run off the picture.
    std::size_t first = tp.moves.size(), last = 0;
    for (std::size_t i = 0; i < tp.moves.size(); ++i)
        if (tp.moves[i].kind == Move::Kind::Linear && tp.moves[i].e > 0) {
            first = std::min(first, i);
            last = i;
        }
    // The height of a strand on the bed, from the bottom strands: anything extruded higher is
    // a lift-over or a channel.
    double bed_z = 1e300;
    for (const Move& mv : tp.moves)
        if (mv.kind == Move::Kind::Linear && mv.e > 0 && mv.role == Role::BottomStrand)
            bed_z = std::min(bed_z, mv.to.z);
    const double w = 0.45;
    Vec3 pos = tp.start_position;
    std::vector<std::pair<Vec2, Vec2>> lifted;
    for (std::size_t i = 0; i < tp.moves.size(); ++i) {
        const Move& mv = tp.moves[i];
        if (mv.kind != Move::Kind::Linear)
            continue;
        Vec2 a{pos.x, pos.y}, c{mv.to.x, mv.to.y};
        const bool up = pos.z > bed_z + 0.05 || mv.to.z > bed_z + 0.05;
        pos = mv.to;
        if (a == c)
            continue;
        if (mv.e > 0) {
            if (mv.role == Role::TopStrand && up)
                lifted.emplace_back(a, c); // drawn over the rest, below
            else
                svg.line(a, c, role_colour(mv.role), w, "stroke-linecap=\"round\"");
        } else if (i > first && i < last) {
            svg.line(a, c, role_colour(Role::Travel), 0.12, "stroke-dasharray=\"0.6,0.6\"");
        }
    }
    // Lift-overs: the lifted strand's plateau and ramps, outlined so they stand out.
    for (const auto& [a, c] : lifted)
        svg.line(a, c, "#0b4d1a", 1.9 * w, "stroke-linecap=\"round\"");
    for (const auto& [a, c] : lifted)
        svg.line(a, c, "#7fe08f", 0.8 * w, "stroke-linecap=\"round\"");

    // Legend: two rows of roles, the title, a scale bar, and where the part lies on the bed.
    const Vec2 lg{view.x_min + f, view.y_min + 5.4 * f};
    struct Item {
        const char* stroke;
        const char* label;
        bool outlined = false;
    };
    const Item items[] = {{role_colour(Role::BottomStrand), "bottom strands"},
                          {role_colour(Role::TopStrand), "lifted strands"},
                          {"#7fe08f", "lift-overs", true},
                          {role_colour(Role::Channel), "channels"},
                          {role_colour(Role::Travel), "travel"}};
    for (std::size_t i = 0; i < std::size(items); ++i) {
        const Vec2 p = lg + Vec2{static_cast<double>(i % 3) * col, -(i < 3 ? 0.0 : 1.6 * f)};
        if (items[i].outlined)
            svg.line(p, p + Vec2{2.2 * f, 0}, "#0b4d1a", 0.55 * f);
        svg.line(p, p + Vec2{2.2 * f, 0}, items[i].stroke, items[i].outlined ? 0.25 * f : 0.35 * f);
        svg.text(p + Vec2{2.8 * f, -0.35 * f}, items[i].label, f, "#000000", "start");
    }
    svg.text(lg + Vec2{0, 1.8 * f}, title + " (toolpath on the " + pr.name + ", bed coordinates)",
             f, "#000000", "start");
    svg.scale_bar(lg + Vec2{0, -3.9 * f}, std::min(0.3 * size, 2 * col), 0.8 * f);
    // The bed, small, with the part's footprint on it.
    const double bw = pr.bed_x.max - pr.bed_x.min, bh = pr.bed_y.max - pr.bed_y.min;
    if (bw > 0 && bh > 0) {
        const double s = std::min(10 * f / bw, 6.5 * f / bh);
        const Vec2 o{lg.x + 3 * col + 0.5 * f, view.y_min + 0.8 * f};
        auto map = [&](double x, double y) {
            return o + Vec2{(x - pr.bed_x.min) * s, (y - pr.bed_y.min) * s};
        };
        svg.polyline({map(pr.bed_x.min, pr.bed_y.min), map(pr.bed_x.max, pr.bed_y.min),
                      map(pr.bed_x.max, pr.bed_y.max), map(pr.bed_x.min, pr.bed_y.max)},
                     "#888888", 0.08 * f, true);
        svg.polyline({map(b.x_min, b.y_min), map(b.x_max, b.y_min), map(b.x_max, b.y_max),
                      map(b.x_min, b.y_max)},
                     role_colour(Role::BottomStrand), 0.25 * f, true);
        svg.text(map(pr.bed_x.min, pr.bed_y.max) + Vec2{0, 0.3 * f}, "on the bed", 0.8 * f,
                 "#555555", "start");
    }
    return svg.str();
}

} // namespace pdw::gcode

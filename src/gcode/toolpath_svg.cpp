#include "gcode/toolpath_svg.hpp"

#include "core/svg.hpp"

#include <algorithm>

namespace pdw::gcode {

std::string render_toolpath_svg(const Toolpath& tp, const presets::Printer& pr,
                                const std::string& title) {
    Box2 b = tp.extrusion_bounds;
    if (b.x_min > b.x_max)
        b = {pr.bed_x.min, pr.bed_y.min, pr.bed_x.max, pr.bed_y.max};
    double m = 8;
    Box2 view{b.x_min - m, b.y_min - m - 8, b.x_max + m, b.y_max + m};
    double span = std::max(view.x_max - view.x_min, view.y_max - view.y_min);
    SvgWriter svg(view, std::clamp(1200.0 / span, 4.0, 40.0));
    svg.title(title);
    auto colour = [](Role r) { return role_colour(r); };
    Vec3 pos = tp.start_position;
    for (const Move& mv : tp.moves) {
        if (mv.kind != Move::Kind::Linear)
            continue;
        Vec2 a{pos.x, pos.y}, c{mv.to.x, mv.to.y};
        if (!(a == c)) {
            if (mv.e > 0)
                svg.line(a, c, colour(mv.role), 0.45, "stroke-linecap=\"round\"");
            else
                svg.line(a, c, colour(Role::Travel), 0.12, "stroke-dasharray=\"0.6,0.6\"");
        }
        pos = mv.to;
    }
    Vec2 lg{view.x_min + 2, view.y_min + 5};
    const std::pair<Role, const char*> items[] = {{Role::BottomStrand, "bottom strands"},
                                                  {Role::TopStrand, "lifted strands"},
                                                  {Role::Channel, "channels"},
                                                  {Role::Travel, "travel"}};
    for (std::size_t i = 0; i < 4; ++i) {
        Vec2 p = lg + Vec2{static_cast<double>(i) * 22.0, 0};
        svg.line(p, p + Vec2{4, 0}, colour(items[i].first), 0.8);
        svg.text(p + Vec2{5, -0.5}, items[i].second, 1.8, "#000000", "start");
    }
    svg.text(lg + Vec2{0, -3.5}, title + " (toolpath, bed coordinates, mm)", 1.8, "#000000",
             "start");
    return svg.str();
}

} // namespace pdw::gcode

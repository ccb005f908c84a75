#include "gcode/toolpath_svg.hpp"

#include "core/svg.hpp"
#include "gcode/lint.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::gcode {

namespace {

constexpr Role PDWCAM_ROLES[] = {Role::BottomStrand, Role::TopStrand, Role::Channel, Role::Travel};

/// pdwcam's colour for its own role names (and the PrusaSlicer names it writes as ;TYPE:), a
/// fixed palette in order of appearance for any other.
std::string colour_of(const std::string& name, int index) {
    for (Role r : PDWCAM_ROLES)
        if (name == role_type_name(r) || name == role_viewer_name(r))
            return role_colour(r);
    static const char* palette[] = {"#7b3fb0", "#c43c39", "#2a9d8f", "#b8860b",
                                    "#4e79a7", "#e377c2", "#8c564b", "#17becf"};
    return palette[static_cast<std::size_t>(index) % std::size(palette)];
}

/// The legend's words for pdwcam's roles; a file's own names as they are.
std::string legend_label(const std::string& name) {
    const std::pair<Role, const char*> ours[] = {{Role::BottomStrand, "bottom strands"},
                                                 {Role::TopStrand, "lifted strands"},
                                                 {Role::Channel, "channels"}};
    for (const auto& [r, label] : ours)
        if (name == role_type_name(r) || name == role_viewer_name(r))
            return label;
    return name;
}

bool is_top_strand(const std::string& name) {
    return name == role_type_name(Role::TopStrand) || name == role_viewer_name(Role::TopStrand);
}

} // namespace

DrawnPath drawn_path(const Toolpath& tp) {
    DrawnPath p;
    for (Role r : PDWCAM_ROLES)
        p.roles.push_back(role_type_name(r));
    Vec3 pos = tp.start_position;
    for (const Move& mv : tp.moves) {
        if (mv.kind != Move::Kind::Linear)
            continue;
        p.segments.push_back({pos, mv.to, mv.e > 0, static_cast<int>(mv.role)});
        pos = mv.to;
    }
    return p;
}

DrawnPath read_drawn_path(const std::string& path, LintOptions o, LintReport* lint) {
    DrawnPath p;
    o.on_segment = [&](const MotionSegment& s) {
        const std::string_view name = s.role.empty() ? std::string_view("(no ;TYPE:)") : s.role;
        int role = -1;
        for (std::size_t i = 0; i < p.roles.size() && role < 0; ++i)
            if (p.roles[i] == name)
                role = static_cast<int>(i);
        if (role < 0) {
            p.roles.emplace_back(name);
            role = static_cast<int>(p.roles.size()) - 1;
        }
        p.segments.push_back({s.from, s.to, s.e > 0, role});
    };
    LintReport r = lint_file(path, o);
    if (lint)
        *lint = std::move(r);
    return p;
}

std::string render_toolpath_svg(const Toolpath& tp, const presets::Printer& pr,
                                const std::string& title) {
    return render_toolpath_svg(drawn_path(tp), pr, title);
}

std::string render_toolpath_svg(const DrawnPath& path, const presets::Printer& pr,
                                const std::string& title) {
    Box2 b = Box2::empty();
    double bed_z = 1e300;
    std::size_t first = path.segments.size(), last = 0;
    std::vector<char> used(path.roles.size(), 0);
    for (std::size_t i = 0; i < path.segments.size(); ++i) {
        const auto& s = path.segments[i];
        if (!s.extruding || (s.a.x == s.b.x && s.a.y == s.b.y))
            continue; // a travel, or an unretraction in place
        b.expand({s.a.x, s.a.y});
        b.expand({s.b.x, s.b.y});
        bed_z = std::min(bed_z, std::min(s.a.z, s.b.z));
        first = std::min(first, i);
        last = i;
        used[static_cast<std::size_t>(s.role)] = 1;
    }
    if (b.x_min > b.x_max)
        b = {pr.bed_x.min, pr.bed_y.min, pr.bed_x.max, pr.bed_y.max};
    const double size = std::max({b.x_max - b.x_min, b.y_max - b.y_min, 1.0});
    const double f = std::clamp(0.022 * size, 1.2, 3.0); // legend font, mm
    const double m = std::max(4.0, 2 * f);
    struct Item {
        std::string stroke, label;
        bool outlined = false, dashed = false;
    };
    std::vector<Item> items;
    std::vector<std::string> colour(path.roles.size());
    bool lifts = false;
    for (std::size_t i = 0; i < path.roles.size(); ++i)
        colour[i] = colour_of(path.roles[i], static_cast<int>(i));
    for (const auto& s : path.segments)
        lifts =
            lifts || (s.extruding && is_top_strand(path.roles[static_cast<std::size_t>(s.role)]) &&
                      std::max(s.a.z, s.b.z) > bed_z + 0.05);
    for (std::size_t i = 0; i < path.roles.size(); ++i)
        if (used[i])
            items.push_back({colour[i], legend_label(path.roles[i])});
    if (lifts)
        items.push_back({"#7fe08f", "lift-overs", true});
    items.push_back({role_colour(Role::Travel), "travel", false, true});
    const std::size_t rows = (items.size() + 2) / 3;
    const double col = 15 * f, legend_w = 3 * col + 13 * f;
    const double legend_h = (6.9 + 1.6 * static_cast<double>(rows)) * f;
    Box2 view{b.x_min - m, b.y_min - m - legend_h,
              std::max(b.x_max + m, b.x_min - m + legend_w + f), b.y_max + m};
    const double span = std::max(view.x_max - view.x_min, view.y_max - view.y_min);
    SvgWriter svg(view, std::clamp(1200.0 / span, 4.0, 40.0));
    svg.title(title);
    // Travel between the first and the last extrusion only: the moves from the start G-code's
    // position and to the parking position run off the picture.
    const double w = 0.45;
    std::vector<std::pair<Vec2, Vec2>> lifted;
    for (std::size_t i = 0; i < path.segments.size(); ++i) {
        const auto& s = path.segments[i];
        const Vec2 a{s.a.x, s.a.y}, c{s.b.x, s.b.y};
        if (a == c)
            continue;
        const std::size_t role = static_cast<std::size_t>(s.role);
        if (s.extruding) {
            if (is_top_strand(path.roles[role]) && std::max(s.a.z, s.b.z) > bed_z + 0.05)
                lifted.emplace_back(a, c); // drawn over the rest, below
            else
                svg.line(a, c, colour[role], w, "stroke-linecap=\"round\"");
        } else if (i > first && i < last) {
            svg.line(a, c, role_colour(Role::Travel), 0.12, "stroke-dasharray=\"0.6,0.6\"");
        }
    }
    // Lift-overs: the lifted strand's plateau and ramps, outlined so they stand out.
    for (const auto& [a, c] : lifted)
        svg.line(a, c, "#0b4d1a", 1.9 * w, "stroke-linecap=\"round\"");
    for (const auto& [a, c] : lifted)
        svg.line(a, c, "#7fe08f", 0.8 * w, "stroke-linecap=\"round\"");

    // Legend: rows of roles, the title, a scale bar, and where the part lies on the bed.
    const Vec2 lg{view.x_min + f, view.y_min + (3.8 + 1.6 * static_cast<double>(rows)) * f};
    for (std::size_t i = 0; i < items.size(); ++i) {
        const Vec2 p =
            lg + Vec2{static_cast<double>(i % 3) * col, -1.6 * f * static_cast<double>(i / 3)};
        if (items[i].outlined)
            svg.line(p, p + Vec2{2.2 * f, 0}, "#0b4d1a", 0.55 * f);
        svg.line(p, p + Vec2{2.2 * f, 0}, items[i].stroke, items[i].outlined ? 0.25 * f : 0.35 * f,
                 items[i].dashed ? "stroke-dasharray=\"0.5,0.3\"" : "");
        const std::string label = items[i].label;
        svg.text(p + Vec2{2.8 * f, -0.35 * f}, label, fitting_font(label, col - 3.2 * f, f),
                 "#000000", "start");
    }
    const std::string caption = title + " (toolpath on the " + pr.name + ", bed coordinates)";
    svg.text(lg + Vec2{0, 1.8 * f}, caption, fitting_font(caption, 3 * col, f), "#000000", "start");
    svg.scale_bar(lg + Vec2{0, -(1.6 * static_cast<double>(rows) + 2.3) * f},
                  std::min(0.3 * size, 2 * col), 0.8 * f);
    // The bed, small, with the part's footprint on it.
    const double bw = pr.bed_x.max - pr.bed_x.min, bh = pr.bed_y.max - pr.bed_y.min;
    if (bw > 0 && bh > 0) {
        const double s = std::min(10 * f / bw, (legend_h - 2.5 * f) / bh);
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

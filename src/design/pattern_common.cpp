// What every pattern type shares (frames, strands, the scale limits) and the dispatch over
// Pattern::shape to the type's own file (pattern_<type>.cpp).
#include "core/error.hpp"
#include "core/text.hpp"
#include "design/pattern_types.hpp"

#include <cmath>
#include <variant>

namespace pdw::design {

namespace detail {

Frame frame_of(const Pattern& p) {
    return {p.offset_mm, p.rotation_deg * PI / 180.0};
}

Vec2 to_local(const Pattern& p, Vec2 q) {
    return rotated(q - p.offset_mm, -p.rotation_deg * PI / 180);
}

Vec2 dir_to_local(const Pattern& p, Vec2 d) {
    return rotated(d, -p.rotation_deg * PI / 180);
}

Strand make_strand(std::string id, int pattern, std::vector<Vec2> pts, bool closed,
                   const Frame& f) {
    Strand s;
    s.id = std::move(id);
    s.pattern = pattern;
    s.closed = closed;
    for (auto& p : pts)
        p = f.to_design(p);
    s.points = std::move(pts);
    s.control_points = s.points;
    return s;
}

void ScaleCheck::fail(const Pattern& p, const std::string& key, const std::string& what) const {
    throw InputError(design.file, p.json_path + (key.empty() ? "" : "/" + key), what);
}

void ScaleCheck::extent(const Pattern& p, const std::string& key, double size) const {
    if (!(size <= MAX_EXTENT_MM))
        fail(p, key,
             "the pattern would span " + mm(size) + ", more than any printer bed (" +
                 mm(MAX_EXTENT_MM) + ")");
    // Longer than the bed's diagonal: it cannot fit however it is placed, so it is refused
    // before thousands of strands are generated and crossed (the planner's exact check of the
    // placed design comes later).
    const presets::Printer& pr = design.presets.printer;
    const double diagonal = std::hypot(pr.bed_x.max - pr.bed_x.min, pr.bed_y.max - pr.bed_y.min);
    if (diagonal > 0 && size > diagonal + 1e-9)
        fail(p, key,
             "the pattern would span " + mm(size) + ", more than the diagonal of " + pr.name +
                 "'s bed (" + mm(diagonal) + "): it cannot fit however it is placed");
}

void ScaleCheck::too_many(const Pattern& p, const char* what, int rows, int columns,
                          int per_shape) const {
    if (static_cast<double>(rows) * columns * per_shape > MAX_CROSSINGS)
        fail(p, "",
             std::string("too many ") + what + " (" + std::to_string(rows) + " x " +
                 std::to_string(columns) + ") for any printer bed");
}

std::string ScaleCheck::mm(double v) {
    return format_number(v, 3) + " mm";
}

namespace {

template <std::size_t... I> std::vector<std::string> names(std::index_sequence<I...>) {
    return {type_name(std::type_identity<std::variant_alternative_t<I, Pattern::Shape>>{})...};
}

template <std::size_t I = 0>
Pattern::Shape parse_alternative(JsonObject& o, const std::string& type) {
    if constexpr (I == std::variant_size_v<Pattern::Shape>) {
        throw std::logic_error("unknown pattern type \"" + type + "\" passed the reader");
    } else {
        using T = std::variant_alternative_t<I, Pattern::Shape>;
        if (type == type_name(std::type_identity<T>{}))
            return parse_shape(o, std::type_identity<T>{});
        return parse_alternative<I + 1>(o, type);
    }
}

} // namespace

std::vector<std::string> pattern_type_names() {
    return names(std::make_index_sequence<std::variant_size_v<Pattern::Shape>>{});
}

Pattern::Shape parse_pattern_shape(JsonObject& o, const std::string& type) {
    return parse_alternative(o, type);
}

void check_pattern_scale(const Design& design, double width_mm) {
    const ScaleCheck check{design, width_mm};
    for (const Pattern& p : design.patterns) {
        if (!(std::abs(p.offset_mm.x) <= ScaleCheck::MAX_EXTENT_MM &&
              std::abs(p.offset_mm.y) <= ScaleCheck::MAX_EXTENT_MM))
            check.fail(p, "offset_mm",
                       "offset " + format_point(p.offset_mm) +
                           " mm places the pattern beyond any printer bed");
        std::visit([&](const auto& shape) { check_scale(p, shape, check); }, p.shape);
    }
}

LatticeIndex pattern_lattice_index(const Design& d, const StrandGraph& g, const Crossing& c) {
    const Strand& a = g.strands[c.strand[0]];
    const Strand& b = g.strands[c.strand[1]];
    if (a.pattern != b.pattern || a.family < 0 || &a == &b)
        return {};
    const Pattern& p = d.patterns[a.pattern];
    const CrossingOf x{p, a, b, c};
    return std::visit([&](const auto& shape) { return lattice_index(shape, x); }, p.shape);
}

} // namespace detail

std::optional<Lattice> pattern_lattice(const Pattern& p, std::string* why) {
    return std::visit([&](const auto& shape) { return detail::lattice(shape, why); }, p.shape);
}

bool is_single_strand(const Pattern& p) {
    return std::visit([](const auto& shape) { return detail::single_strand(shape); }, p.shape);
}

void resize_to_lattice(Pattern& p, int columns, int rows) {
    std::visit([&](auto& shape) { detail::resize(shape, columns, rows); }, p.shape);
}

std::vector<Strand> generate_strands(const Design& design) {
    std::vector<Strand> out;
    for (std::size_t pi = 0; pi < design.patterns.size(); ++pi) {
        const Pattern& p = design.patterns[pi];
        const detail::Frame f = detail::frame_of(p);
        std::visit(
            [&](const auto& shape) { detail::generate(shape, static_cast<int>(pi), p.id, f, out); },
            p.shape);
    }
    for (auto& s : out) {
        s.s.assign(s.points.size(), 0.0);
        for (std::size_t i = 1; i < s.points.size(); ++i)
            s.s[i] = s.s[i - 1] + norm(s.points[i] - s.points[i - 1]);
        s.length = s.s.back() + (s.closed ? norm(s.points.front() - s.points.back()) : 0.0);
    }
    return out;
}

} // namespace pdw::design

// The circles pattern: a square lattice of circles overlapping their four neighbours.
#include "design/pattern_types.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::design::detail {

namespace {

double pitch_of(const CirclesPattern& c) {
    return c.radius_mm * (2 - c.overlap);
}

std::vector<Vec2> circle_points(Vec2 c, double r, double start_rad) {
    int n = std::max(64, static_cast<int>(std::ceil(2 * PI * r / CURVE_SEGMENT_MM)));
    n = (n + 7) / 8 * 8;
    std::vector<Vec2> pts;
    pts.reserve(n);
    for (int i = 0; i < n; ++i) {
        double a = start_rad + 2 * PI * i / n;
        pts.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
    }
    return pts;
}

} // namespace

bool single_strand(const CirclesPattern&) {
    return false;
}

const char* type_name(std::type_identity<CirclesPattern>) {
    return "circles";
}

CirclesPattern parse_shape(JsonObject& o, std::type_identity<CirclesPattern>) {
    CirclesPattern c;
    c.rows = o.integer("rows", 1, 500);
    c.columns = o.integer("columns", 1, 500);
    c.radius_mm = o.positive("radius_mm");
    c.overlap = o.in_range("overlap", 0.1, 0.0, 0.58);
    return c;
}

void check_scale(const Pattern& p, const CirclesPattern& c, const ScaleCheck& check) {
    // The span along the longer side, exactly: centres (n - 1) pitches apart, plus a diameter.
    check.extent(p, "radius_mm", pitch_of(c) * (std::max(c.columns, c.rows) - 1) + 2 * c.radius_mm);
    if (c.radius_mm < check.width_mm)
        check.fail(p, "radius_mm",
                   "radius " + ScaleCheck::mm(c.radius_mm) + " is less than the strand width " +
                       ScaleCheck::mm(check.width_mm) + ": the circle would print as a blob");
    // Sampled at ~0.25 mm (64 points at least) per circle: bound the points generated.
    const double per_circle = std::max(64.0, 2 * PI * c.radius_mm / CURVE_SEGMENT_MM);
    if (static_cast<double>(c.rows) * c.columns * per_circle > 1e6)
        check.fail(p, "",
                   std::to_string(c.rows) + " x " + std::to_string(c.columns) +
                       " circles of radius " + ScaleCheck::mm(c.radius_mm) +
                       " make more than 1000000 strand points; print fewer or smaller circles");
    check.too_many(p, "circles", c.rows, c.columns, 4);
}

void generate(const CirclesPattern& c, int pi, const std::string& pid, const Frame& f,
              std::vector<Strand>& out) {
    const double pitch = pitch_of(c);
    double w = (c.columns - 1) * pitch, h = (c.rows - 1) * pitch;
    for (int j = 0; j < c.rows; ++j)
        for (int i = 0; i < c.columns; ++i) {
            Vec2 centre{-w / 2 + i * pitch, -h / 2 + j * pitch};
            // Start on a diagonal, away from the crossings with the four neighbours.
            Strand s = make_strand(pid + ".c" + std::to_string(i + 1) + "_" + std::to_string(j + 1),
                                   pi, circle_points(centre, c.radius_mm, -0.75 * PI), true, f);
            s.control_points.clear();
            for (int k = 0; k < 8; ++k) // the rest shape: a periodic spline through 8 points
                s.control_points.push_back(
                    f.to_design(centre + Vec2{c.radius_mm * std::cos(-0.75 * PI + k * PI / 4),
                                              c.radius_mm * std::sin(-0.75 * PI + k * PI / 4)}));
            s.spline = true;
            s.family = 0;
            s.lat_i = i;
            s.lat_j = j;
            out.push_back(std::move(s));
        }
}

LatticeIndex lattice_index(const CirclesPattern& cp, const CrossingOf& x) {
    const Strand& a = x.a;
    const Strand& b = x.b;
    const Strand& lo = (a.lat_j < b.lat_j || (a.lat_j == b.lat_j && a.lat_i < b.lat_i)) ? a : b;
    const Strand& hi = &lo == &a ? b : a;
    const double pitch = pitch_of(cp);
    double w = (cp.columns - 1) * pitch, h = (cp.rows - 1) * pitch;
    Vec2 centre{-w / 2 + lo.lat_i * pitch, -h / 2 + lo.lat_j * pitch};
    Vec2 q = to_local(x.p, x.c.pos) - centre;
    if (hi.lat_j == lo.lat_j && hi.lat_i == lo.lat_i + 1)
        return {lo.lat_i, lo.lat_j, q.y < 0 ? 0 : 1, true};
    if (hi.lat_i == lo.lat_i && hi.lat_j == lo.lat_j + 1)
        return {lo.lat_i, lo.lat_j, q.x < 0 ? 2 : 3, true};
    return {};
}

std::optional<Lattice> lattice(const CirclesPattern& c, std::string*) {
    const double pitch = pitch_of(c);
    return Lattice{"circles", pitch, pitch, c.columns, c.rows};
}

void resize(CirclesPattern& c, int columns, int rows) {
    c.columns = columns + 1; // n units of crossings between n + 1 circles
    c.rows = rows + 1;
}

} // namespace pdw::design::detail

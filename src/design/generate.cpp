// Pattern generators: design patterns -> sampled strands in design coordinates.
#include "design/spline.hpp"
#include "design/strand_graph.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pdw::design {

namespace {

constexpr double CURVE_SEGMENT_MM = 0.25; // sampling of splines and circles

struct Frame {
    Vec2 offset;
    double rot_rad;
    Vec2 to_design(Vec2 local) const { return offset + rotated(local, rot_rad); }
};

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

void finish_strand(Strand& s) {
    s.s.assign(s.points.size(), 0.0);
    for (std::size_t i = 1; i < s.points.size(); ++i)
        s.s[i] = s.s[i - 1] + norm(s.points[i] - s.points[i - 1]);
    s.length = s.s.back() + (s.closed ? norm(s.points.front() - s.points.back()) : 0.0);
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

void add_grid(const GridPattern& g, int pi, const std::string& pid, const Frame& f,
              std::vector<Strand>& out) {
    // With no strands in one direction the others span just twice the overhang.
    double w = std::max(0, g.columns - 1) * g.pitch_x_mm,
           h = std::max(0, g.rows - 1) * g.pitch_y_mm;
    double x0 = -w / 2, y0 = -h / 2;
    for (int j = 0; j < g.rows; ++j) {
        double y = y0 + j * g.pitch_y_mm;
        Strand s = make_strand(pid + ".row" + std::to_string(j + 1), pi,
                               {{x0 - g.overhang_mm, y}, {x0 + w + g.overhang_mm, y}}, false, f);
        s.family = 0;
        s.lat_j = j;
        out.push_back(std::move(s));
    }
    for (int i = 0; i < g.columns; ++i) {
        double x = x0 + i * g.pitch_x_mm;
        Strand s = make_strand(pid + ".col" + std::to_string(i + 1), pi,
                               {{x, y0 - g.overhang_mm}, {x, y0 + h + g.overhang_mm}}, false, f);
        s.family = 1;
        s.lat_i = i;
        out.push_back(std::move(s));
    }
}

std::vector<Vec2> square_loop(Vec2 lo, double side) {
    return {lo, {lo.x + side, lo.y}, {lo.x + side, lo.y + side}, {lo.x, lo.y + side}};
}

void add_squares(const SquaresPattern& q, int pi, const std::string& pid, const Frame& f,
                 std::vector<Strand>& out) {
    double pitch = 2 * q.side_mm * (1 - q.overlap);
    double w = (q.columns - 1) * pitch + q.side_mm, h = (q.rows - 1) * pitch + q.side_mm;
    Vec2 origin{-w / 2, -h / 2};
    for (int j = 0; j < q.rows; ++j)
        for (int i = 0; i < q.columns; ++i) {
            Vec2 lo = origin + Vec2{i * pitch, j * pitch};
            Strand s =
                make_strand(pid + ".sq" + std::to_string(i + 1) + "_" + std::to_string(j + 1), pi,
                            square_loop(lo, q.side_mm), true, f);
            s.family = 0;
            s.lat_i = i;
            s.lat_j = j;
            out.push_back(std::move(s));
        }
    if (!q.interleaved)
        return;
    for (int j = 0; j + 1 < q.rows; ++j)
        for (int i = 0; i + 1 < q.columns; ++i) {
            Vec2 lo = origin + Vec2{i * pitch + pitch / 2, j * pitch + pitch / 2};
            Strand s =
                make_strand(pid + ".in" + std::to_string(i + 1) + "_" + std::to_string(j + 1), pi,
                            square_loop(lo, q.side_mm), true, f);
            s.family = 1;
            s.lat_i = i;
            s.lat_j = j;
            out.push_back(std::move(s));
        }
}

void add_circles(const CirclesPattern& c, int pi, const std::string& pid, const Frame& f,
                 std::vector<Strand>& out) {
    double pitch = c.radius_mm * (2 - c.overlap);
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

void add_curve(const CurvePattern& c, int pi, const std::string& pid, const Frame& f,
               std::vector<Strand>& out) {
    Strand s = make_strand(pid, pi, sample_curve(c.points, c.closed, c.spline, CURVE_SEGMENT_MM),
                           c.closed, f);
    s.control_points.clear();
    for (const auto& p : c.points)
        s.control_points.push_back(f.to_design(p));
    s.spline = c.spline;
    s.role = c.role;
    out.push_back(std::move(s));
}

} // namespace

std::vector<Strand> generate_strands(const Design& design) {
    std::vector<Strand> out;
    for (std::size_t pi = 0; pi < design.patterns.size(); ++pi) {
        const Pattern& p = design.patterns[pi];
        Frame f{p.offset_mm, p.rotation_deg * PI / 180.0};
        int idx = static_cast<int>(pi);
        std::visit(
            [&](const auto& shape) {
                using T = std::decay_t<decltype(shape)>;
                if constexpr (std::is_same_v<T, GridPattern>)
                    add_grid(shape, idx, p.id, f, out);
                else if constexpr (std::is_same_v<T, SquaresPattern>)
                    add_squares(shape, idx, p.id, f, out);
                else if constexpr (std::is_same_v<T, CirclesPattern>)
                    add_circles(shape, idx, p.id, f, out);
                else
                    add_curve(shape, idx, p.id, f, out);
            },
            p.shape);
    }
    for (auto& s : out)
        finish_strand(s);
    return out;
}

// ---- Strand geometry queries ----

namespace {
// Segment index k and local fraction for arc length `arc` (wrapped for closed strands).
std::pair<std::size_t, double> locate(const Strand& st, double arc) {
    if (st.closed) {
        arc = std::fmod(arc, st.length);
        if (arc < 0)
            arc += st.length;
    } else {
        arc = std::clamp(arc, 0.0, st.length);
    }
    auto it = std::upper_bound(st.s.begin(), st.s.end(), arc);
    std::size_t k = it == st.s.begin() ? 0 : static_cast<std::size_t>(it - st.s.begin()) - 1;
    std::size_t nseg = st.segment_count();
    if (k >= nseg)
        k = nseg - 1;
    std::size_t k1 = (k + 1) % st.points.size();
    double seg_len = norm(st.points[k1] - st.points[k]);
    double t = seg_len > 0 ? (arc - st.s[k]) / seg_len : 0.0;
    return {k, std::clamp(t, 0.0, 1.0)};
}
} // namespace

std::vector<double> Strand::sharp_corners(double min_turn_deg) const {
    std::vector<double> out;
    if (spline)
        return out;
    const std::size_t np = points.size();
    const double limit = std::cos(min_turn_deg * PI / 180);
    for (std::size_t i = 0; i < np; ++i) {
        if (!closed && (i == 0 || i + 1 == np))
            continue;
        Vec2 u = normalized(points[i] - points[(i + np - 1) % np]);
        Vec2 w = normalized(points[(i + 1) % np] - points[i]);
        if (dot(u, w) < limit)
            out.push_back(s[i]);
    }
    return out;
}

Vec2 Strand::point_at(double arc) const {
    auto [k, t] = locate(*this, arc);
    Vec2 a = points[k], b = points[(k + 1) % points.size()];
    return a + t * (b - a);
}

Vec2 Strand::tangent_at(double arc) const {
    auto [k, t] = locate(*this, arc);
    (void)t;
    return normalized(points[(k + 1) % points.size()] - points[k]);
}

Box2 StrandGraph::bounds() const {
    Box2 b = Box2::empty();
    for (const auto& s : strands)
        for (const auto& p : s.points)
            b.expand(p);
    return b;
}

} // namespace pdw::design

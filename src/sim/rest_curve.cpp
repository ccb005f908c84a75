#include "sim/rest_curve.hpp"

#include "design/spline.hpp"

#include <atomic>
#include <cmath>

namespace pdw::sim {

namespace {

constexpr double SAMPLE_MM = 0.25; // straight parts near fillets, and fillet arcs

// Polyline vertices that are corners (turn by more than ~0.5 degrees).
bool is_corner(Vec2 a, Vec2 b, Vec2 c) {
    Vec2 u = normalized(b - a), v = normalized(c - b);
    return std::abs(cross(u, v)) > 0.01 || dot(u, v) < 0;
}

std::atomic<std::uint64_t> g_next_curve_id{1};

} // namespace

RestCurve::RestCurve(const design::Strand& strand, double fillet_mm)
    : m_closed(strand.closed), m_id(g_next_curve_id.fetch_add(1, std::memory_order_relaxed)) {
    const auto& P = strand.points;
    const std::size_t n = P.size();
    std::vector<Vec2> pts;
    std::vector<double> par;
    bool corners = false;
    if (!strand.spline)
        for (std::size_t i = 0; i < n && !corners; ++i) {
            if (!strand.closed && (i == 0 || i + 1 == n))
                continue;
            corners = is_corner(P[(i + n - 1) % n], P[i], P[(i + 1) % n]);
        }
    if (!corners) {
        pts = P;
        par = strand.s;
        if (strand.closed)
            par.push_back(strand.length);
    } else {
        // The parameter stays the sharp polyline's arc length (the crossings' coordinates);
        // positions follow the filleted path.
        std::size_t segs = strand.segment_count();
        auto vertex_s = [&](std::size_t i) { return i < n ? strand.s[i] : strand.length; };
        auto trim = [&](std::size_t i) { // fillet set-back at vertex i (0 at open ends)
            if (!strand.closed && (i == 0 || i + 1 >= n))
                return 0.0;
            Vec2 a = P[(i + n - 1) % n], b = P[i % n], c = P[(i + 1) % n];
            if (!is_corner(a, b, c))
                return 0.0;
            double turn =
                std::acos(std::clamp(dot(normalized(b - a), normalized(c - b)), -1.0, 1.0));
            double d = fillet_mm * std::tan(turn / 2);
            return std::min(d, 0.45 * std::min(norm(b - a), norm(c - b)));
        };
        for (std::size_t k = 0; k < segs; ++k) {
            Vec2 a = P[k], b = P[(k + 1) % n];
            double s0 = vertex_s(k), s1 = vertex_s(k + 1), len = s1 - s0;
            double d0 = trim(k), d1 = trim((k + 1) % n);
            if (d0 > 0) { // arc of the fillet at vertex k, second half
                Vec2 prev = P[(k + n - 1) % n];
                Vec2 p0 = a + d0 / norm(a - prev) * (prev - a), p1 = a + d0 / len * (b - a);
                int m = std::max(2, static_cast<int>(std::ceil(2 * d0 / SAMPLE_MM)));
                for (int i = m / 2; i < m; ++i) { // quadratic Bezier through the corner
                    double u = static_cast<double>(i) / m;
                    Vec2 q = (1 - u) * (1 - u) * p0 + 2 * u * (1 - u) * a + u * u * p1;
                    pts.push_back(q);
                    par.push_back(s0 - d0 + 2 * d0 * u);
                }
            }
            // straight part
            double a0 = s0 + d0, a1 = s1 - d1;
            int m = std::max(1, static_cast<int>(std::ceil((a1 - a0) / SAMPLE_MM)));
            for (int i = 0; i < m; ++i) {
                double sv = a0 + (a1 - a0) * i / m;
                pts.push_back(a + (sv - s0) / len * (b - a));
                par.push_back(sv);
            }
            if (d1 > 0) { // first half of the fillet at vertex k + 1
                Vec2 c = P[(k + 2) % n];
                Vec2 p0 = b + d1 / len * (a - b), p1 = b + d1 / norm(c - b) * (c - b);
                int mm = std::max(2, static_cast<int>(std::ceil(2 * d1 / SAMPLE_MM)));
                for (int i = 0; i < mm / 2; ++i) {
                    double u = static_cast<double>(i) / mm;
                    pts.push_back((1 - u) * (1 - u) * p0 + 2 * u * (1 - u) * b + u * u * p1);
                    par.push_back(s1 - d1 + 2 * d1 * u);
                }
            } else if (k + 1 == segs && !strand.closed) {
                pts.push_back(b);
                par.push_back(s1);
            }
        }
        if (strand.closed) {
            // The loop starts at vertex 0, inside its fillet: rotate so the parameters increase
            // from the first sample and close at first + length.
            std::size_t first = 0;
            while (first < par.size() && par[first] < 0)
                ++first;
            std::vector<Vec2> p2;
            std::vector<double> t2;
            for (std::size_t i = first; i < par.size(); ++i) {
                p2.push_back(pts[i]);
                t2.push_back(par[i]);
            }
            for (std::size_t i = 0; i < first; ++i) {
                p2.push_back(pts[i]);
                t2.push_back(par[i] + strand.length);
            }
            t2.push_back(t2.front() + strand.length);
            pts = std::move(p2);
            par = std::move(t2);
        }
    }
    design::CubicSpline2 sp(pts, par, strand.closed);
    m_p = sp.knots();
    m_m = sp.second_derivatives();
    m_t = sp.params();
}

} // namespace pdw::sim

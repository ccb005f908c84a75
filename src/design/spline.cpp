#include "design/spline.hpp"

#include <cmath>

namespace pdw::design {

namespace {

// Solves a tridiagonal system (sub a, diag b, super c) in place; d is the right-hand side.
std::vector<double> solve_tridiagonal(std::vector<double> a, std::vector<double> b,
                                      std::vector<double> c, std::vector<double> d) {
    std::size_t n = d.size();
    for (std::size_t i = 1; i < n; ++i) {
        double w = a[i] / b[i - 1];
        b[i] -= w * c[i - 1];
        d[i] -= w * d[i - 1];
    }
    std::vector<double> x(n);
    x[n - 1] = d[n - 1] / b[n - 1];
    for (std::size_t i = n - 1; i-- > 0;)
        x[i] = (d[i] - c[i] * x[i + 1]) / b[i];
    return x;
}

// Cyclic tridiagonal system via Sherman-Morrison (a[0] couples to x[n-1], c[n-1] to x[0]).
std::vector<double> solve_cyclic(const std::vector<double>& a, std::vector<double> b,
                                 const std::vector<double>& c, const std::vector<double>& d) {
    std::size_t n = d.size();
    double gamma = -b[0];
    double alpha = c[n - 1], beta = a[0];
    b[0] -= gamma;
    b[n - 1] -= alpha * beta / gamma;
    std::vector<double> x = solve_tridiagonal(a, b, c, d);
    std::vector<double> u(n, 0.0);
    u[0] = gamma;
    u[n - 1] = alpha;
    std::vector<double> z = solve_tridiagonal(a, b, c, u);
    double fact = (x[0] + beta * x[n - 1] / gamma) / (1.0 + z[0] + beta * z[n - 1] / gamma);
    for (std::size_t i = 0; i < n; ++i)
        x[i] -= fact * z[i];
    return x;
}

} // namespace

namespace {
std::vector<double> chord_params(const std::vector<Vec2>& points, bool closed) {
    std::vector<double> t(points.size() + (closed ? 1 : 0), 0.0);
    for (std::size_t i = 1; i < t.size(); ++i)
        t[i] = t[i - 1] + norm(points[i % points.size()] - points[i - 1]);
    return t;
}
} // namespace

CubicSpline2::CubicSpline2(const std::vector<Vec2>& points, bool closed)
    : CubicSpline2(points, chord_params(points, closed), closed) {}

CubicSpline2::CubicSpline2(const std::vector<Vec2>& points, std::vector<double> params, bool closed)
    : m_p(points), m_t(std::move(params)) {
    if (closed)
        m_p.push_back(points.front());
    std::size_t n = m_p.size();
    m_m.assign(n, Vec2{});
    if (n == 2)
        return; // a straight segment
    for (int axis = 0; axis < 2; ++axis) {
        auto coord = [&](std::size_t i) { return axis == 0 ? m_p[i].x : m_p[i].y; };
        std::vector<double> sol;
        if (!closed) {
            // Natural spline: M0 = Mn-1 = 0; interior equations for M1..Mn-2.
            std::size_t k = n - 2;
            std::vector<double> a(k), b(k), c(k), d(k);
            for (std::size_t r = 0; r < k; ++r) {
                std::size_t i = r + 1;
                double h0 = m_t[i] - m_t[i - 1], h1 = m_t[i + 1] - m_t[i];
                a[r] = h0;
                b[r] = 2 * (h0 + h1);
                c[r] = h1;
                d[r] = 6 * ((coord(i + 1) - coord(i)) / h1 - (coord(i) - coord(i - 1)) / h0);
            }
            std::vector<double> inner = solve_tridiagonal(a, b, c, d);
            sol.assign(n, 0.0);
            for (std::size_t r = 0; r < k; ++r)
                sol[r + 1] = inner[r];
        } else {
            // Periodic: unknowns M0..Mn-2 (Mn-1 = M0).
            std::size_t k = n - 1;
            std::vector<double> a(k), b(k), c(k), d(k);
            for (std::size_t i = 0; i < k; ++i) {
                std::size_t im = (i + k - 1) % k;
                double h0 = m_t[i == 0 ? k : i] - m_t[i == 0 ? k - 1 : i - 1];
                double h1 = m_t[i + 1] - m_t[i];
                double ym = coord(im), y0 = coord(i), y1 = coord(i + 1);
                a[i] = h0;
                b[i] = 2 * (h0 + h1);
                c[i] = h1;
                d[i] = 6 * ((y1 - y0) / h1 - (y0 - ym) / h0);
            }
            std::vector<double> inner = solve_cyclic(a, b, c, d);
            sol.assign(n, 0.0);
            for (std::size_t i = 0; i < k; ++i)
                sol[i] = inner[i];
            sol[n - 1] = inner[0];
        }
        for (std::size_t i = 0; i < n; ++i)
            (axis == 0 ? m_m[i].x : m_m[i].y) = sol[i];
    }
}

Vec2 CubicSpline2::eval(std::size_t k, double u) const {
    double h = m_t[k + 1] - m_t[k];
    double A = 1 - u, B = u;
    auto f = [&](double p0, double p1, double m0, double m1) {
        return A * p0 + B * p1 + ((A * A * A - A) * m0 + (B * B * B - B) * m1) * h * h / 6.0;
    };
    return {f(m_p[k].x, m_p[k + 1].x, m_m[k].x, m_m[k + 1].x),
            f(m_p[k].y, m_p[k + 1].y, m_m[k].y, m_m[k + 1].y)};
}

std::vector<Vec2> sample_curve(const std::vector<Vec2>& points, bool closed, bool spline,
                               double max_segment_mm) {
    // A polyline (or a two-point spline, which is straight) keeps its vertices: straight
    // segments are exact and need no subdivision.
    if (!spline || points.size() == 2)
        return points;
    std::vector<Vec2> out;
    CubicSpline2 sp(points, closed);
    for (std::size_t k = 0; k < sp.span_count(); ++k) {
        int n = std::max(8, static_cast<int>(std::ceil(sp.span_length_param(k) / max_segment_mm)));
        for (int i = 0; i < n; ++i)
            out.push_back(sp.eval(k, static_cast<double>(i) / n));
    }
    if (!closed)
        out.push_back(points.back());
    return out;
}

} // namespace pdw::design

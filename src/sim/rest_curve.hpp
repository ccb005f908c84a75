#pragma once
// The rest shape X(s) of a strand as a C² interpolating cubic spline in arc length (internal to
// src/sim). Polyline corners are rounded by fillets of a given radius first (a printed corner is
// rounded by the nozzle), so the rest curvature and with it the energy are smooth in the
// sliding coordinates.

#include "design/strand_graph.hpp"
#include "sim/rod_math.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace pdw::sim {

class RestCurve {
  public:
    RestCurve() = default;
    /// `fillet_mm`: radius of the fillets at polyline corners.
    RestCurve(const design::Strand& strand, double fillet_mm);

    bool closed() const { return m_closed; }
    /// Unique to each curve built (copies share it): a memo keyed on it and a material
    /// coordinate never mistakes another curve's point for this one's.
    std::uint64_t id() const { return m_id; }
    double length() const { return m_t.back() - m_t.front(); }

    /// Rest position (z = 0) at arc length s (wrapped for closed strands, extrapolated linearly
    /// past open ends).
    template <class T> V3<T> at(const T& s) const {
        double shift = 0;
        bool beyond = false;
        const std::size_t k = locate(value_of(s), shift, beyond);
        double h = m_t[k + 1] - m_t[k];
        T u = (s - shift - m_t[k]) / h;
        T A = 1.0 - u;
        T c0 = (A * A * A - A) * (h * h / 6.0), c1 = (u * u * u - u) * (h * h / 6.0);
        if (beyond) { // beyond an end: straight on
            c0 = T(0.0);
            c1 = T(0.0);
        }
        return {A * m_p[k].x + u * m_p[k + 1].x + c0 * m_m[k].x + c1 * m_m[k + 1].x,
                A * m_p[k].y + u * m_p[k + 1].y + c0 * m_m[k].y + c1 * m_m[k + 1].y, T(0.0)};
    }

    /// at() with its first and second derivatives in s (the closed forms of at()'s jets).
    void at_derivatives(double s, Vec2& p, Vec2& d1, Vec2& d2) const {
        double shift = 0;
        bool beyond = false;
        const std::size_t k = locate(s, shift, beyond);
        const double sv = s - shift;
        const double h = m_t[k + 1] - m_t[k], u = (sv - m_t[k]) / h, A = 1.0 - u;
        const double c0 = beyond ? 0 : (A * A * A - A) * (h * h / 6.0);
        const double c1 = beyond ? 0 : (u * u * u - u) * (h * h / 6.0);
        const double e0 = beyond ? 0 : -(3 * A * A - 1) * h / 6.0; // dc0/ds
        const double e1 = beyond ? 0 : (3 * u * u - 1) * h / 6.0;  // dc1/ds
        const double f0 = beyond ? 0 : A, f1 = beyond ? 0 : u;     // d2c0/ds2, d2c1/ds2
        p = A * m_p[k] + u * m_p[k + 1] + c0 * m_m[k] + c1 * m_m[k + 1];
        d1 = (1.0 / h) * (m_p[k + 1] - m_p[k]) + e0 * m_m[k] + e1 * m_m[k + 1];
        d2 = f0 * m_m[k] + f1 * m_m[k + 1];
    }

  private:
    /// The knot span of arc length s, the whole lengths `shift` a closed strand's s is wrapped
    /// by, and whether s lies beyond an open strand's ends.
    std::size_t locate(double s, double& shift, bool& beyond) const {
        shift = 0;
        if (m_closed) {
            const double L = length();
            shift = std::floor((s - m_t.front()) / L) * L;
        }
        const double sv = s - shift;
        beyond = !m_closed && (sv < m_t.front() || sv > m_t.back());
        return span_of(sv);
    }
    std::size_t span_of(double s) const {
        auto it = std::upper_bound(m_t.begin(), m_t.end(), s);
        std::size_t k = it == m_t.begin() ? 0 : static_cast<std::size_t>(it - m_t.begin()) - 1;
        return std::min(k, m_t.size() - 2);
    }
    std::vector<Vec2> m_p, m_m;
    std::vector<double> m_t;
    bool m_closed = false;
    std::uint64_t m_id = 0;
};

} // namespace pdw::sim

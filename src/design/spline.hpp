#pragma once
// C² interpolating cubic splines through points (natural for open curves, periodic for closed),
// parametrised by chord length.

#include "core/geometry.hpp"

#include <vector>

namespace pdw::design {

class CubicSpline2 {
  public:
    /// `points`: at least 2 (open) or 3 (closed) distinct consecutive points.
    CubicSpline2(const std::vector<Vec2>& points, bool closed);
    /// With explicit increasing knot parameters (closed: one more than points, for the seam).
    CubicSpline2(const std::vector<Vec2>& points, std::vector<double> params, bool closed);
    std::size_t span_count() const { return m_t.size() - 1; }
    double span_length_param(std::size_t k) const { return m_t[k + 1] - m_t[k]; }
    /// Position at local parameter u in [0, 1] of span k.
    Vec2 eval(std::size_t k, double u) const;
    const std::vector<Vec2>& knots() const { return m_p; }
    const std::vector<Vec2>& second_derivatives() const { return m_m; }
    const std::vector<double>& params() const { return m_t; }

  private:
    std::vector<Vec2> m_p;   ///< knots (closed: first repeated at the end)
    std::vector<Vec2> m_m;   ///< second derivatives at the knots
    std::vector<double> m_t; ///< knot parameters
};

/// Samples a spline (or a polyline when `spline` is false) into a polyline whose segments are at
/// most `max_segment_mm` long. Closed: the last point does not repeat the first.
std::vector<Vec2> sample_curve(const std::vector<Vec2>& points, bool closed, bool spline,
                               double max_segment_mm);

} // namespace pdw::design

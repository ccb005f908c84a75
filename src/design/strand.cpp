// Strand geometry queries (the generators are in pattern_<type>.cpp).
#include "design/strand_graph.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::design {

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

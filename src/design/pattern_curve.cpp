// The curve pattern: one strand through given points (C² spline or polyline), open or closed,
// structural or an actuation strand. Not periodic.
#include "core/error.hpp"
#include "core/text.hpp"
#include "design/pattern_types.hpp"
#include "design/spline.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace pdw::design::detail {

namespace {
constexpr std::size_t MAX_CURVE_POINTS = 200000;
} // namespace

bool single_strand(const CurvePattern&) {
    return true;
}

const char* type_name(std::type_identity<CurvePattern>) {
    return "curve";
}

CurvePattern parse_shape(JsonObject& o, std::type_identity<CurvePattern>) {
    CurvePattern c;
    const nlohmann::json& pts = o.array("points");
    for (std::size_t i = 0; i < pts.size(); ++i)
        c.points.push_back(
            json_vec2(pts[i], o.file(), o.pointer("points") + "/" + std::to_string(i)));
    c.closed = o.boolean("closed", false);
    std::string interp = o.one_of("interpolation", {"spline", "polyline"}, "spline");
    c.spline = interp == "spline";
    std::size_t need = c.closed ? 3 : 2;
    if (c.points.size() < need)
        o.fail("points", std::string("a") + (c.closed ? " closed" : "n open") +
                             " curve needs at least " + std::to_string(need) + " points");
    for (std::size_t i = 0; i + 1 < c.points.size(); ++i)
        if (norm(c.points[i + 1] - c.points[i]) < 1e-6)
            throw InputError(o.file(), o.pointer("points") + "/" + std::to_string(i + 1),
                             "repeats the previous point");
    if (c.closed && norm(c.points.front() - c.points.back()) < 1e-6)
        o.fail("points", "a closed curve must not repeat its first point at the end "
                         "(it closes by itself)");
    std::string role = o.one_of("role", {"strand", "actuation"}, "strand");
    c.role = role == "actuation" ? StrandRole::Actuation : StrandRole::Structural;
    return c;
}

void check_scale(const Pattern& p, const CurvePattern& v, const ScaleCheck& check) {
    for (std::size_t k = 0; k < v.points.size(); ++k)
        if (!(std::abs(v.points[k].x) <= ScaleCheck::MAX_EXTENT_MM &&
              std::abs(v.points[k].y) <= ScaleCheck::MAX_EXTENT_MM))
            check.fail(p, "points/" + std::to_string(k),
                       "point " + format_point(v.points[k]) + " mm lies beyond any printer bed");
    if (v.points.size() > MAX_CURVE_POINTS)
        check.fail(p, "points",
                   std::to_string(v.points.size()) + " points: at most " +
                       std::to_string(MAX_CURVE_POINTS) +
                       " per curve (thin the polyline; pdwcam's splines need far fewer)");
}

void generate(const CurvePattern& c, int pi, const std::string& pid, const Frame& f,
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

LatticeIndex lattice_index(const CurvePattern&, const CrossingOf&) {
    return {}; // not periodic
}

std::optional<Lattice> lattice(const CurvePattern&, std::string* why) {
    if (why)
        *why = "a curve is not a periodic pattern";
    return std::nullopt;
}

void resize(CurvePattern&, int, int) {
    throw std::logic_error("resize_to_lattice on a curve, which has no lattice");
}

} // namespace pdw::design::detail

#include "design/spline.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::design;

namespace {
// Second derivative of span k at local u by central differences in the spline's parameter.
Vec2 second_derivative(const CubicSpline2& s, std::size_t k, double u) {
    double h = 1e-4, L = s.span_length_param(k);
    Vec2 a = s.eval(k, u - h), b = s.eval(k, u), c = s.eval(k, u + h);
    return (1.0 / (h * h * L * L)) * (a - 2.0 * b + c);
}
} // namespace

TEST(Spline, InterpolatesItsPoints) {
    std::vector<Vec2> pts = {{0, 0}, {10, 5}, {20, -3}, {30, 4}};
    CubicSpline2 s(pts, false);
    for (std::size_t k = 0; k < s.span_count(); ++k) {
        EXPECT_NEAR(norm(s.eval(k, 0) - pts[k]), 0, 1e-12);
        EXPECT_NEAR(norm(s.eval(k, 1) - pts[k + 1]), 0, 1e-12);
    }
}

TEST(Spline, IsC2AtInteriorKnotsAndNaturalAtEnds) {
    std::vector<Vec2> pts = {{0, 0}, {10, 5}, {20, -3}, {30, 4}, {36, 0}};
    CubicSpline2 s(pts, false);
    for (std::size_t k = 0; k + 1 < s.span_count(); ++k) {
        Vec2 left = second_derivative(s, k, 1 - 1e-3), right = second_derivative(s, k + 1, 1e-3);
        EXPECT_NEAR(norm(left - right), 0, 2e-3 * (1 + norm(left)));
    }
    EXPECT_NEAR(norm(second_derivative(s, 0, 1e-3)), 0, 5e-3);
}

TEST(Spline, ClosedSplineIsPeriodicAndNearlyACircleThroughEightPoints) {
    std::vector<Vec2> pts;
    for (int i = 0; i < 8; ++i)
        pts.push_back({8 * std::cos(i * PI / 4), 8 * std::sin(i * PI / 4)});
    CubicSpline2 s(pts, true);
    ASSERT_EQ(s.span_count(), 8u);
    Vec2 end = second_derivative(s, 7, 1 - 1e-3), start = second_derivative(s, 0, 1e-3);
    EXPECT_NEAR(norm(end - start), 0, 2e-3 * norm(start));
    // Radial error of an 8-point periodic cubic through a circle: below 0.5 % of the radius.
    for (std::size_t k = 0; k < 8; ++k)
        for (double u = 0; u <= 1; u += 0.1)
            EXPECT_NEAR(norm(s.eval(k, u)), 8.0, 0.04);
}

TEST(Spline, SamplingKeepsPolylinesExact) {
    std::vector<Vec2> pts = {{0, 0}, {10, 0}, {10, 10}};
    EXPECT_EQ(sample_curve(pts, false, false, 0.25).size(), 3u);
    auto sampled = sample_curve(pts, false, true, 0.25);
    EXPECT_GT(sampled.size(), 40u);
    EXPECT_EQ(sampled.front(), pts.front());
    EXPECT_EQ(sampled.back(), pts.back());
}

#include "gcode/estimate.hpp"

#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::gcode;

namespace {
presets::Printer mk3s() {
    return presets::PresetLibrary::printer("\"prusa-mk3s\"", "t", "", "");
}
Move line_to(double x, double y, double z, double e, double f) {
    Move m;
    m.to = {x, y, z};
    m.e = e;
    m.feed_mm_per_min = f;
    return m;
}
} // namespace

TEST(Estimate, SingleMoveMatchesTheTrapezoid) {
    presets::Printer p = mk3s();
    // 100 mm along X at 50 mm/s, extruding: acceleration min(1250, X max 1000) = 1000 mm/s²,
    // start and end at the X jerk (8 mm/s); E component small enough not to limit.
    std::vector<Move> moves = {line_to(100, 0, 0.5, 1.0, 3000)};
    MotionEstimate est = estimate_motion(moves, {0, 0, 0.5}, p);
    double a = 1000, v = 50, vj = 8, L = 100;
    double expected = 2 * (v - vj) / a + (L - 2 * (v * v - vj * vj) / (2 * a)) / v;
    EXPECT_NEAR(est.total_s, expected, 1e-9);
}

TEST(Estimate, NeverBelowLengthOverFeedAndClampsToMachineMaxima) {
    presets::Printer p = mk3s();
    std::vector<Move> moves = {line_to(10, 0, 0.5, 0, 6000), line_to(10, 10, 0.5, 0, 6000),
                               line_to(0, 0, 0.5, 0, 60000), line_to(0, 0, 20, 0, 6000)};
    MotionEstimate est = estimate_motion(moves, {0, 0, 0.5}, p);
    double floor = 10 / 100.0 + 10 / 100.0 + std::sqrt(200.0) / 200.0 /* clamped to 200 mm/s */ +
                   19.5 / 12.0 /* Z clamped to 12 mm/s */;
    EXPECT_GE(est.total_s, floor);
    EXPECT_LT(est.total_s, floor * 1.5);
    double sum = 0;
    for (double t : est.move_s)
        sum += t;
    EXPECT_NEAR(sum, est.total_s, 1e-12);
}

TEST(Estimate, FormatsDurationsLikeSlicers) {
    EXPECT_EQ(format_duration(42.4), "42s");
    EXPECT_EQ(format_duration(725), "12m 5s");
    EXPECT_EQ(format_duration(3723), "1h 2m 3s");
}

// The speed-accuracy study's own logic (the front, the errors) on hand-made data, and the study
// at its tiny size: every case produces a converged, finite point, so docs/speed-accuracy.md
// cannot rot.
#include "runs.hpp"
#include "study.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace pdw::study {
namespace {

Point pt(double t, double e, bool converged = true) {
    Point p;
    p.time_s = t;
    p.error = e;
    p.converged = converged;
    return p;
}

TEST(Study, ParetoFrontAndMargin) {
    // (1 s, 10 %), (2 s, 1 %) and (4 s, 0.1 %) are the front; (3 s, 2 %) is behind (2 s, 1 %):
    // x1.5 slower at twice the error, so x2 (the larger). A failed point is never on the front
    // and beats nothing.
    std::vector<Point> p = {pt(1, 0.1), pt(2, 0.01), pt(4, 0.001), pt(3, 0.02),
                            pt(0.1, 1e-6, false)};
    auto front = pareto_front(p);
    EXPECT_EQ(front, (std::vector<std::size_t>{0, 1, 2}));
    EXPECT_DOUBLE_EQ(front_margin(p, 1), 1);
    EXPECT_DOUBLE_EQ(front_margin(p, 3), 2);
    EXPECT_GT(front_margin(p, 4), 1e100);
    // Slower at the same error is behind by the time ratio; equal points do not beat each other.
    std::vector<Point> q = {pt(1, 0.01), pt(5, 0.01), pt(1, 0.01)};
    EXPECT_EQ(pareto_front(q), (std::vector<std::size_t>{0, 2}));
    EXPECT_DOUBLE_EQ(front_margin(q, 1), 5);
    EXPECT_DOUBLE_EQ(front_margin(q, 0), 1);
    // Within 10 %: 5 % slower than a point with 1 % less error; the most accurate point is on
    // the front however slow.
    std::vector<Point> w = {pt(1, 0.0099), pt(1.05, 0.01), pt(9, 0.001)};
    EXPECT_NEAR(front_margin(w, 1), 1.05, 1e-12);
    EXPECT_DOUBLE_EQ(front_margin(w, 2), 1);
    // Errors below 1e-9 are equal: 1e-10 in 2 s is x2 behind 1e-12 in 1 s.
    std::vector<Point> r = {pt(1, 1e-12), pt(2, 1e-10)};
    EXPECT_DOUBLE_EQ(front_margin(r, 1), 2);
}

TEST(Study, ErrorsInterpolateOverHalfATurnAndTakeTheMirrorImage) {
    Outcome ref, a;
    for (int k = 0; k < 36; ++k) {
        const double t = 5.0 * k;
        ref.e.emplace_back(t, 2 + std::cos(2 * t * M_PI / 180));
    }
    // The same curve at every 30 deg: the chord's error at 15 deg, cos 30 deg - (cos 0 +
    // cos 60 deg) / 2, over the largest E (3).
    for (int k = 0; k < 6; ++k) {
        const double t = 30.0 * k;
        a.e.emplace_back(t, 2 + std::cos(2 * t * M_PI / 180));
    }
    EXPECT_NEAR(error_same_directions(a, ref), 0, 1e-12);
    EXPECT_NEAR(error_interpolated(a, ref), (std::cos(M_PI / 6) - 0.75) / 3, 1e-12);
    // Displacements: the mirror image out of plane is the same state.
    Outcome u, v;
    u.u = {{1, 0, 0.5}, {0, 2, -1}};
    v.u = {{1, 0, -0.5}, {0, 2, 1}};
    EXPECT_NEAR(error_displacement(u, v), 0, 1e-15);
    v.u[1].x = 0.1;
    EXPECT_NEAR(error_displacement(u, v), 0.1 / std::sqrt(5.01), 1e-12); // over |v| max
    // No crossings (a column): the largest displacement anywhere decides.
    Outcome c1, c2;
    c1.value = 2.1;
    c2.value = 2;
    EXPECT_NEAR(error_displacement(c1, c2), 0.05, 1e-12);
}

// Every case of the study at its tiny size: converged points with finite errors a few per cent
// at most (coarse references), the failure map's plain Newton failing where the full ladder
// succeeds, and outputs that name every case.
TEST(Study, TinyStudyRunsEveryPart) {
    StudyOptions so;
    so.source_dir = PDWCAM_SOURCE_DIR;
    so.tiny = true;
    so.repeats = 1;
    auto cases = run_speed_accuracy(so);
    ASSERT_GE(cases.size(), 5u);
    for (const auto& c : cases) {
        ASSERT_FALSE(c.points.empty()) << c.id;
        for (const auto& p : c.points) {
            EXPECT_TRUE(p.converged) << c.id << ": " << p.note;
            EXPECT_TRUE(std::isfinite(p.error)) << c.id;
            EXPECT_LT(p.error, 0.05) << c.id << " " << p.setting;
            EXPECT_GT(p.time_s, 0) << c.id;
        }
        EXPECT_GE(c.default_margin, 1) << c.id;
        const std::string svg = chart_svg(c);
        EXPECT_NE(svg.find("<svg"), std::string::npos);
        EXPECT_NE(svg.find("</svg>"), std::string::npos);
    }
    auto failures = run_failure_map(so);
    ASSERT_GE(failures.size(), 2u);
    const FailureRow& limit = failures[0];
    ASSERT_EQ(limit.rungs.size(), ladder_names().size());
    EXPECT_FALSE(limit.rungs.front().converged); // plain Newton, the whole pull in one step
    EXPECT_FALSE(limit.rungs.front().cause.empty());
    EXPECT_TRUE(limit.rungs.back().converged);
    EXPECT_NE(failures.back().note.find("refused"), std::string::npos) << failures.back().note;
    auto models = run_model_choice(so);
    ASSERT_EQ(models.size(), 2u);
    for (const auto& m : models)
        EXPECT_LT(m.difference_same, 0.01) << m.id << " chose " << m.chosen;
    const std::string csv = points_csv(cases);
    const std::string md = report_markdown(cases, failures, models, "speed-accuracy", 1);
    for (const auto& c : cases) {
        EXPECT_NE(csv.find(c.id), std::string::npos) << c.id;
        EXPECT_NE(md.find(c.id + ".svg"), std::string::npos) << c.id;
    }
}

} // namespace
} // namespace pdw::study

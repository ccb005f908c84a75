// `pdwcam inverse`: the symmetry classes against hand counts, profiles identical across a class
// (each member homogenised on its own), round trips from the paper's designs, infeasible
// targets, shard merging and determinism.
#include "core/error.hpp"
#include "design/strand_graph.hpp"
#include "inverse/inverse.hpp"
#include "job/job.hpp"
#include "sim/homogenize.hpp"
#include "support/examples.hpp"

#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>

namespace pdw::inverse {
namespace {

std::string example_path(const std::string& name) {
    return std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name;
}

// A target on an example's geometry, the objectives given as JSON text.
Target target_for(const std::string& example, int columns, int rows, const std::string& states,
                  const std::string& objectives, const std::string& search = "{}") {
    std::string text = R"({"pdwcam_inverse": 1, "name": "test", "base": ")" +
                       example_path(example) + R"(", "cell": {"columns": )" +
                       std::to_string(columns) + R"(, "rows": )" + std::to_string(rows) +
                       R"(, "states": )" + states + R"(}, "objectives": )" + objectives +
                       R"(, "search": )" + search + "}";
    return parse_target(text, "test-target.json");
}

Space space_of(const std::string& example, int columns, int rows,
               const std::vector<std::string>& codes) {
    return build_space(test::load_example(example), columns, rows, codes, "t", "/cell");
}

// E of a profile along theta (design frame) as seen in orientation `point`.
double e_at(const Space& sp, const Profile& p, int point, double theta) {
    return sim::tangent_sample(p.tangent, p.area_mm2, sp.source_theta(point, theta)).e_n_per_mm;
}

TEST(InverseSymmetry, TwoByTwoGridWithAFixedSliderHasSevenClasses) {
    // Sites (0,0), (1,0), (0,1), (1,1) of a 2 x 2 cell, states F or V (the vertical strand
    // slides). Rotations by 90 degrees turn V into H, which is not allowed, and on a 2 x 2
    // torus the mirrors act on the sites as the identity; what is left are the 4 lattice
    // translations. Burnside: (16 + 3 x 2^2) / 4 = 7 classes: no F; one F; two F in a row, in
    // a column, on a diagonal; three F; four F (the paper's Fig. 4 cells and the two uniform
    // ones).
    Space sp = space_of("fig4-cell-one-fused.json", 2, 2, {"F", "V"});
    EXPECT_EQ(sp.group.size(), 4u);
    auto classes = sp.classes();
    EXPECT_EQ(classes.size(), 7u);
    std::size_t members = 0;
    for (const auto& c : classes)
        members += sp.class_size(c);
    EXPECT_EQ(members, 16u); // the classes partition the space
}

TEST(InverseSymmetry, TwoByTwoGridWithEitherSliderHasFifteenClasses) {
    // States F, H, V. On the 2 x 2 torus the 90-degree rotation and the diagonal mirror act as
    // the transposition (i, j) -> (j, i) with H <-> V; with the translations, 8 distinct
    // actions. Burnside over 3^4 = 81: identity 81; the 3 translations (two 2-cycles each)
    // 3^2 = 9 each; the 4 transposition-like elements: two with two fixed sites (only F is
    // fixed by H <-> V) and one 2-cycle: 1 x 1 x 3 = 3; two 4-cycles with the swap: 3. Total
    // (81 + 27 + 4 x 3) / 8 = 15.
    Space sp = space_of("fig4-cell-one-fused.json", 2, 2, {"F", "H", "V"});
    EXPECT_EQ(sp.group.size(), 8u);
    auto classes = sp.classes();
    EXPECT_EQ(classes.size(), 15u);
    std::size_t members = 0;
    for (const auto& c : classes)
        members += sp.class_size(c);
    EXPECT_EQ(members, 81u);
}

TEST(InverseSymmetry, ThreeByThreeClassesPartitionTheSpace) {
    Space sp = space_of("grid-fused-20x20.json", 3, 3, {"F", "H", "V"});
    EXPECT_EQ(sp.group.size(), 72u); // 9 translations x the 8 operations of the square
    auto classes = sp.classes();
    std::size_t members = 0;
    std::set<Assignment> reps;
    for (const auto& c : classes) {
        members += sp.class_size(c);
        EXPECT_EQ(sp.canonical(c), c);
        reps.insert(c);
    }
    EXPECT_EQ(members, 19683u);
    EXPECT_EQ(reps.size(), classes.size());
}

// Every member of a class, homogenised on its own, has the representative's profile seen
// through the member's symmetry: what lets the search homogenise one member per class.
void expect_profiles_follow_the_class(const std::string& example, int columns, int rows,
                                      const std::vector<std::string>& codes, std::size_t stride,
                                      double tolerance) {
    design::Design base = test::load_example(example);
    Space sp = build_space(base, columns, rows, codes, "t", "/cell");
    auto classes = sp.classes();
    ASSERT_FALSE(classes.empty());
    int checked = 0;
    double worst = 0;
    for (std::size_t k = 0; k < classes.size(); k += stride) {
        const Assignment& rep = classes[k];
        Profile p = homogenise(with_assignment(base, sp, rep));
        ASSERT_TRUE(p.ok) << p.reason;
        std::set<Assignment> seen;
        for (const Symmetry& g : sp.group) {
            Assignment member = sp.apply(g, rep);
            if (!seen.insert(member).second)
                continue;
            Profile q = homogenise(with_assignment(base, sp, member));
            ASSERT_TRUE(q.ok) << q.reason;
            for (double theta = 0; theta < 180; theta += 15) {
                double want = e_at(sp, p, g.point, theta), got = e_at(sp, q, 0, theta);
                // Relative, with mechanisms (1e-4 of the largest modulus) against the largest.
                double dev = std::abs(got - want) / std::max(want, 1e-3 * p.e_max);
                worst = std::max(worst, dev);
                EXPECT_LE(dev, tolerance)
                    << example << " class " << sp.text(rep) << " member " << sp.text(member)
                    << " at " << theta << " deg: " << got << " against " << want;
            }
            ++checked;
        }
    }
    std::printf("%s: %d members checked, largest deviation %.2e\n", example.c_str(), checked,
                worst);
    EXPECT_GT(checked, 10);
}

TEST(InverseSymmetry, GridMembersHaveTheTransformedProfile) {
    expect_profiles_follow_the_class("fig4-cell-one-fused.json", 2, 2, {"F", "H", "V"}, 1, 1e-6);
}

TEST(InverseSymmetry, SquaresMembersHaveTheTransformedProfile) {
    expect_profiles_follow_the_class("squares-type2.json", 1, 1, {"F", "H", "V"}, 97, 1e-6);
}

TEST(InverseSymmetry, CirclesMembersHaveTheTransformedProfile) {
    // Circles are polygons of 0.25 mm chords and rods of 0.25 mm edges that start at one
    // point of the circle: symmetric only to the discretisation (docs/inverse.md).
    expect_profiles_follow_the_class("circles-sliding.json", 1, 1, {"F", "S"}, 1, 1e-2);
}

TEST(InverseSpace, WrittenCellsGiveTheSlidersTheSearchMeant) {
    // The design file's codes (H / V, S1 / S2) select the same sliders as the in-memory
    // assignment (first / second strand), at every crossing of a whole specimen.
    for (const char* example :
         {"fig4-cell-one-fused.json", "squares-type2.json", "circles-sliding.json"}) {
        design::Design base = test::load_example(example);
        Space sp = build_space(base, 1, 1, {"F", "S"}, "t", "/cell");
        auto classes = sp.classes();
        const Assignment& x = classes[classes.size() / 2];
        design::Design a = with_assignment(base, sp, x);
        // The written form: the example with the cell's codes.
        nlohmann::json ex = nlohmann::json::parse([&] {
            std::ifstream f(example_path(example));
            return std::string(std::istreambuf_iterator<char>(f), {});
        }());
        ex["patterns"][0]["connections"] = {{"cell", {{"types", sp.cell_codes(x)}}}};
        design::Design b = design::parse_design(ex.dump(), example_path(example));
        auto ga = job::strand_graph(a), gb = job::strand_graph(b);
        ASSERT_EQ(ga.crossings.size(), gb.crossings.size());
        int sliding = 0;
        for (std::size_t c = 0; c < ga.crossings.size(); ++c) {
            EXPECT_EQ(ga.crossings[c].type, gb.crossings[c].type) << example << " crossing " << c;
            EXPECT_EQ(ga.crossings[c].sliding_strand(), gb.crossings[c].sliding_strand())
                << example << " crossing " << c;
            sliding += ga.crossings[c].type == design::ConnectionType::Sliding;
        }
        EXPECT_GT(sliding, 0) << example;
    }
}

// The profile of an example as a target: E at 12 directions within 1 %.
std::string profile_objectives(const std::string& example) {
    design::Design d = test::load_example(example);
    sim::HomogenizationOptions o;
    for (double t = 0; t < 180; t += 15)
        o.thetas_deg.push_back(t);
    sim::HomogenizationResult r = job::preview(d, o);
    EXPECT_TRUE(r.converged);
    std::string e = "[";
    for (const auto& s : r.samples)
        e += std::string(e.size() > 1 ? "," : "") + R"({"theta_deg": )" +
             std::to_string(s.theta_deg) + R"(, "N_per_mm": )" + std::to_string(s.e_n_per_mm) +
             R"(, "tolerance": 0.01})";
    return R"({"E": )" + e + "]}";
}

// The best design's own homogenisation (from the design file inverse writes) meets the target.
void expect_round_trip(const std::string& example, int columns, int rows,
                       const std::string& states) {
    Target t =
        target_for(example, columns, rows, states, profile_objectives(example), R"({"verify": 2})");
    Options o;
    Result r = screen(t, o);
    verify(t, r, o);
    ASSERT_FALSE(r.ranked.empty());
    const Candidate& best = r.ranked.front();
    EXPECT_TRUE(best.met) << example << ": best " << r.spaces[0].text(best.member) << " distance "
                          << best.distance;
    EXPECT_TRUE(best.verified);
    EXPECT_TRUE(best.refused.empty());
    // Independently: parse the written design and homogenise it as `preview` does.
    design::Design d = design::parse_design(design_json(t, r, best), t.base_file);
    sim::HomogenizationOptions ho;
    for (const Term& term : t.terms)
        ho.thetas_deg.push_back(term.theta_deg);
    sim::HomogenizationResult hr = job::preview(d, ho);
    ASSERT_TRUE(hr.converged);
    for (std::size_t k = 0; k < t.terms.size(); ++k)
        EXPECT_NEAR(std::log(hr.samples[k].e_n_per_mm / *t.terms[k].value), 0, std::log(1.01))
            << example << " at " << t.terms[k].theta_deg;
}

TEST(InverseRoundTrip, Fig4Cells) {
    for (const char* ex : {"fig4-cell-one-fused.json", "fig4-cell-two-fused-row.json",
                           "fig4-cell-two-fused-column.json", "fig4-cell-two-fused-diagonal.json",
                           "fig4-cell-three-fused.json"})
        expect_round_trip(ex, 2, 2, R"(["F", "V"])");
}

TEST(InverseRoundTrip, SquaresTypes) {
    for (const char* ex :
         {"squares-type1.json", "squares-type2.json", "squares-type3.json", "squares-type4.json"})
        expect_round_trip(ex, 1, 1, R"(["F", "H", "V"])");
}

TEST(InverseSearch, AnInfeasibleTargetGivesTheNearestWithTheirDistance) {
    // Along a strand E is the strand's EA / pitch whatever the crossings: 1000 N/mm is out of
    // reach of a 4 mm grid.
    Target t = target_for("fig4-cell-one-fused.json", 2, 2, R"(["F", "V"])",
                          R"({"E": [{"theta_deg": 0, "N_per_mm": 1000}]})");
    Options o;
    Result r = screen(t, o);
    verify(t, r, o);
    ASSERT_EQ(r.ranked.size(), 7u);
    EXPECT_FALSE(r.met());
    EXPECT_GT(r.ranked.front().distance, 1);
    EXPECT_NEAR(achieved(t, r.spaces[0], r.ranked.front(), 0), 171.8, 0.5);
}

std::vector<std::string> texts(const Result& r) {
    std::vector<std::string> out;
    for (const Candidate& c : r.ranked)
        out.push_back(r.spaces[c.param].text(c.member) + " " + std::to_string(c.distance) + " " +
                      (c.verified ? std::to_string(c.print_time_s) : "-"));
    return out;
}

TEST(InverseSearch, ShardsMergeToTheUnshardedResult) {
    Target t = target_for("grid-fused-20x20.json", 2, 3, R"(["F", "H", "V"])",
                          R"({"E": [{"theta_deg": 45, "N_per_mm": 1.5},
                                    {"theta_deg": 90, "min_N_per_mm": 100}]})",
                          R"({"verify": 4})");
    Options o;
    Result whole = screen(t, o);
    verify(t, whole, o);
    std::vector<std::string> shard_json, files;
    for (int i = 0; i < 3; ++i) {
        Options s;
        s.shard_index = i;
        s.shard_count = 3;
        s.sharded = true;
        s.threads = 1;
        Result part = screen(t, s);
        shard_json.push_back(ranked_json(t, part, part.ranked.size()));
        files.push_back("shard" + std::to_string(i + 1) + ".json");
    }
    Result merged = merge_shards(t, shard_json, files);
    verify(t, merged, o);
    EXPECT_EQ(texts(merged), texts(whole));
    EXPECT_EQ(merged.summary.evaluations, whole.summary.evaluations);
    EXPECT_EQ(merged.pareto, whole.pareto);
    // A shard missing, or given twice, is an error.
    EXPECT_THROW(merge_shards(t, {shard_json[0], shard_json[1]}, {files[0], files[1]}), InputError);
    EXPECT_THROW(merge_shards(t, {shard_json[0], shard_json[0], shard_json[2]}, files), InputError);
}

TEST(InverseSearch, EvolutionaryIsDeterministicWhateverTheThreads) {
    Target t = target_for("grid-fused-20x20.json", 4, 4, R"(["F", "H", "V"])",
                          R"({"E": [{"theta_deg": 45, "N_per_mm": 1.2}]})",
                          R"({"method": "evolutionary", "evaluations": 200, "seed": 7})");
    Options one, two;
    one.threads = 1;
    two.threads = 2;
    Result a = screen(t, one), b = screen(t, two);
    EXPECT_EQ(a.summary.method, "evolutionary");
    EXPECT_EQ(texts(a), texts(b));
    EXPECT_LE(a.ranked.size(), 200u);
    for (const Candidate& c : a.ranked)
        EXPECT_EQ(a.spaces[0].canonical(c.member).size(), 16u);
}

TEST(InverseTarget, BadTargetsNameTheJsonPath) {
    auto fails_at = [](const std::string& text, const std::string& where) {
        try {
            parse_target(text, "t.json");
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_EQ(e.where(), where) << e.what();
        }
    };
    const std::string base = R"("base": ")" + example_path("fig4-cell-one-fused.json") + R"(")";
    fails_at(R"({"pdwcam_inverse": 1, )" + base + R"(, "objectives": {"E": [{"N_per_mm": 1}]}})",
             "/");
    fails_at(
        R"({"pdwcam_inverse": 1, )" + base +
            R"(, "cell": {"columns": 2, "rows": 2, "states": ["F", "X"]}, "objectives": {"E": [{"N_per_mm": 1}]}})",
        "/cell/states/1");
    fails_at(R"({"pdwcam_inverse": 1, )" + base +
                 R"(, "cell": {"columns": 5, "rows": 2}, "objectives": {"E": [{"N_per_mm": 1}]}})",
             "/cell/columns");
    fails_at(R"({"pdwcam_inverse": 1, )" + base +
                 R"(, "cell": {"columns": 2, "rows": 2}, "objectives": {"E": [{"theta_deg": 0}]}})",
             "/objectives/E/0");
    fails_at(R"({"pdwcam_inverse": 1, )" + base +
                 R"(, "cell": {"columns": 2, "rows": 2}, "objectives": {}})",
             "/objectives");
    fails_at(
        R"({"pdwcam_inverse": 1, )" + base +
            R"(, "cell": {"columns": 2, "rows": 2}, "objectives": {"E": [{"N_per_mm": 1, "tolerence": 0.1}]}})",
        "/objectives/E/0/tolerence");
}

} // namespace
} // namespace pdw::inverse

// The simulator's sliding limits come from the printed channels: gcode::feature_reach is the
// toolpath's own channel geometry, and job::model_options turns it into the limit gaps.
#include "core/error.hpp"
#include "gcode/compile.hpp"
#include "job/job.hpp"
#include "sim/network.hpp"
#include "support/examples.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

using namespace pdw;

namespace {

// Every row and column alternates: it slides through one crossing's channel and carries the
// next one's, so a slider meets a carried channel's feet after 4 mm.
const char* CHECKER = R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 4, "columns": 4,
    "pitch_mm": 4, "overhang_mm": 6,
    "connections": {"cell": {"types": [["H", "V"], ["V", "H"]]}}}]})";

/// The first half of channels at 90 degrees with d's presets, as the toolpath prints them (on
/// a printable sliding grid): the process's half base, or more where the nozzle's body needs
/// it.
double grid_first_half(const design::Design& d) {
    design::Design grid = design::parse_design(
        R"({"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 6,
        "overhang_mm": 8, "connections": {"default": "sliding"}}]})",
        "grid.json");
    grid.presets = d.presets;
    gcode::CompileResult c = job::compile(grid, false);
    EXPECT_FALSE(c.toolpath.channels.empty());
    double a1 = c.toolpath.channels.at(0).first_half_mm;
    for (const auto& ch : c.toolpath.channels)
        EXPECT_NEAR(std::min(ch.first_half_mm, ch.second_half_mm), a1, 1e-12);
    EXPECT_GE(a1, d.presets.process.channel_half_base_mm);
    return a1;
}

} // namespace

// The reach along a channel's bottom strand is the toolpath's first and second half (plus half
// a bead); along the slider, the channel bead's footprint. Same numbers, not a copy of the rule.
TEST(SlidingLimits, FeatureReachIsTheToolpathsChannelGeometry) {
    for (const char* name : {"grid-sliding-20x20.json", "circles-sliding.json",
                             "squares-type4.json", "fig4-cell-one-fused.json"}) {
        design::Design d = test::load_example(name);
        design::StrandGraph g = job::strand_graph(d);
        gcode::CompileResult c = job::compile(d, false);
        auto reach = gcode::feature_reach(g, d.presets);
        ASSERT_EQ(reach.size(), g.crossings.size());
        const double w = d.presets.process.strand_width_mm;
        ASSERT_FALSE(c.toolpath.channels.empty()) << name;
        for (const gcode::ChannelGeometry& ch : c.toolpath.channels) {
            auto it = std::find_if(g.crossings.begin(), g.crossings.end(),
                                   [&](const auto& x) { return x.id == ch.crossing_id; });
            ASSERT_NE(it, g.crossings.end());
            const auto& r = reach[static_cast<std::size_t>(it - g.crossings.begin())];
            const int bottom = 1 - it->slider;
            double lo = std::min(r.back[bottom], r.fwd[bottom]) - w / 2;
            double hi = std::max(r.back[bottom], r.fwd[bottom]) - w / 2;
            double first = std::min(ch.first_half_mm, ch.second_half_mm);
            double second = std::max(ch.first_half_mm, ch.second_half_mm);
            EXPECT_NEAR(lo, first, 1e-9) << name << " crossing " << ch.crossing_id;
            EXPECT_NEAR(hi, second, 1e-9) << name << " crossing " << ch.crossing_id;
            // Along the slider the channel is one bead wide: its footprint there is the
            // overlap of two beads, w/2 at 90 degrees, longer at shallower angles.
            EXPECT_GE(r.back[it->slider], w / 2 - 1e-12);
            EXPECT_NEAR(r.back[it->slider], r.fwd[it->slider], 1e-12);
        }
    }
}

// A fixed long side moves the reach with it.
TEST(SlidingLimits, TheLongHalfIsWhereTheToolpathPutsIt) {
    design::Design d = design::parse_design(CHECKER, "checker.json");
    d.presets.process.channel_long_side = presets::ChannelSide::Forward;
    design::StrandGraph g = job::strand_graph(d);
    auto reach = gcode::feature_reach(g, d.presets);
    const auto& p = d.presets.process;
    const double w = p.strand_width_mm, a1 = grid_first_half(d);
    int channels = 0;
    for (std::size_t i = 0; i < g.crossings.size(); ++i) {
        const int bottom = 1 - g.crossings[i].slider;
        EXPECT_NEAR(reach[i].back[bottom], a1 + w / 2, 1e-9);
        EXPECT_NEAR(reach[i].fwd[bottom], a1 * (1 + p.channel_extension) + w / 2, 1e-9);
        ++channels;
    }
    EXPECT_EQ(channels, 16);
}

// In the simulator: a slider 1.5 mm from a channel its strand carries is inside that channel's
// feet (1.29-1.55 mm of half base, plus the beads), so the limit pushes back; with a uniform gap
// of the strand width (--sliding-gap 0.5) it would not. The limit is the printed one.
TEST(SlidingLimits, TheSimulatorKeepsAChannelOffTheFeetItsSliderCarries) {
    design::Design d = design::parse_design(CHECKER, "checker.json");
    design::StrandGraph g = job::strand_graph(d);
    const sim::Section sec = job::section(d.presets);
    auto limit_energy = [&](const sim::ModelOptions& mo) {
        auto net = sim::build_patch_model(g, sec, mo);
        double largest = 0;
        for (double delta : {2.5, -2.5}) {
            for (std::size_t s = 0; s < net->slides().size(); ++s) {
                std::vector<double> q = net->state();
                q[static_cast<std::size_t>(net->dof_slide(static_cast<int>(s)))] = delta;
                largest = std::max(largest,
                                   net->energy_by_term(q)[static_cast<int>(sim::Term::SlideLimit)]);
            }
        }
        return largest;
    };
    EXPECT_GT(limit_energy(job::model_options(d)), 1e-3);
    EXPECT_EQ(limit_energy(job::model_options(d, 0.5)), 0.0);
    // The gap itself: the channel bead's footprint plus the carried channel's half and bead.
    sim::ModelOptions mo = job::model_options(d);
    auto reach = mo.feature_reach(g);
    const auto& p = d.presets.process;
    const double w = p.strand_width_mm, a1 = grid_first_half(d);
    for (std::size_t i = 0; i < g.crossings.size(); ++i) {
        const auto& c = g.crossings[i];
        const int strand = c.strand[c.slider];
        // The next crossing along the slider carries a channel on this strand.
        for (std::size_t k = 0; k + 1 < g.along[strand].size(); ++k) {
            if (g.along[strand][k].first != static_cast<int>(i))
                continue;
            auto [next, side] = g.along[strand][k + 1];
            const double gap = sim::limit_gap(mo, &reach, g, w, static_cast<int>(i), true,
                                              sim::LimitFeature::Crossing, next, side);
            EXPECT_GE(gap, w / 2 + a1 + w / 2 - 1e-9);
            EXPECT_LE(gap, w / 2 + a1 * (1 + p.channel_extension) + w / 2 + 1e-9);
        }
    }
}

// The channels' stiffness bias: over a channel's base the carrier bends with the arch's bead
// (job's default: twice the bending stiffness there). It shows where channels carry bending
// (squares Type 3 at 45 degrees: +11 %) and nowhere along straight strands (an arch adds no
// axial stiffness: the sliding grid keeps EA / pitch).
TEST(SlidingLimits, ChannelsStiffenTheirCarrierInBendingOnly) {
    // The process-derived model options with the bias set (job::preview sets the default).
    auto e_at = [](const design::Design& d, double theta, double channel_section) {
        sim::HomogenizationOptions o;
        o.thetas_deg = {theta};
        o.lattice_directions = false;
        o.model = job::model_options(d);
        o.model.channel_section = channel_section;
        return sim::homogenize(d, job::section(d.presets), o).samples.at(0).e_n_per_mm;
    };
    design::Design sq = test::load_example("squares-type3.json");
    const double biased = e_at(sq, 45, 2), plain = e_at(sq, 45, 1);
    EXPECT_GT(biased, 1.05 * plain) << biased << " vs " << plain;
    EXPECT_LT(biased, 1.5 * plain);
    design::Design grid = test::load_example("grid-sliding-20x20.json");
    const double ea_over_pitch = job::section(grid.presets).ea() / 4;
    EXPECT_NEAR(e_at(grid, 0, 2), ea_over_pitch, 1e-3 * ea_over_pitch);
    // The default is the bias.
    sim::HomogenizationOptions o;
    o.thetas_deg = {45};
    o.lattice_directions = false;
    EXPECT_NEAR(job::preview(sq, o).samples.at(0).e_n_per_mm, biased, 1e-9 * biased);
}

// Two channels on one slider move with their own carriers; they cannot pass or overlap each
// other either (the slider's material between them would vanish: the squares Type 2 cell
// pulled across its sliders reached that at 16 % strain, and Newton stalled on a collapsed
// rod). Limit: the two channel beads' footprints, 0.5 mm at 90 degrees.
TEST(SlidingLimits, TwoChannelsOnOneSliderKeepTheirBeadsApart) {
    design::Design d = test::load_example("grid-sliding-20x20.json");
    design::StrandGraph g = job::strand_graph(d);
    auto net = sim::build_patch_model(g, job::section(d.presets), job::model_options(d));
    int pairs = 0;
    for (std::size_t i = 0; i < net->slides().size() && pairs < 5; ++i)
        for (std::size_t j = 0; j < net->slides().size(); ++j) {
            const auto &a = net->slides()[i], &b = net->slides()[j];
            if (a.rod != b.rod || !(b.s - a.s > 3.9 && b.s - a.s < 4.1))
                continue;
            auto limit = [&](double closer) {
                std::vector<double> q = net->state();
                q[static_cast<std::size_t>(net->dof_slide(static_cast<int>(i)))] = closer / 2;
                q[static_cast<std::size_t>(net->dof_slide(static_cast<int>(j)))] = -closer / 2;
                return net->energy_by_term(q)[static_cast<int>(sim::Term::SlideLimit)];
            };
            EXPECT_EQ(limit(3.4), 0.0);  // 0.6 mm apart: free
            EXPECT_GT(limit(3.8), 1e-6); // 0.2 mm apart: inside the beads
            ++pairs;
            break;
        }
    EXPECT_EQ(pairs, 5);
}

// A pattern chooses its channels' long side; the toolpath and the simulator's limits follow it.
TEST(SlidingLimits, APatternsChannelLongSideIsUsedByToolpathAndSimulator) {
    std::string json = CHECKER;
    json.replace(json.find("\"pitch_mm\""), 0, "\"channel_long_side\": \"backward\", ");
    design::Design d = design::parse_design(json, "checker.json");
    ASSERT_EQ(d.presets.process.channel_long_side, presets::ChannelSide::MoreRoom);
    design::StrandGraph g = job::strand_graph(d);
    auto reach = job::model_options(d).feature_reach(g);
    const auto& p = d.presets.process;
    const double w = p.strand_width_mm, a1 = grid_first_half(d);
    for (std::size_t i = 0; i < g.crossings.size(); ++i) {
        const int bottom = 1 - g.crossings[i].slider;
        EXPECT_NEAR(reach[i].fwd[bottom], a1 + w / 2, 1e-9);
        EXPECT_NEAR(reach[i].back[bottom], a1 * (1 + p.channel_extension) + w / 2, 1e-9);
    }
    // The G-code's channels follow the pattern too: a printable sliding grid whose pattern
    // fixes the long side; the simulator's reach (through the job) is the toolpath's.
    design::Design grid = test::load_example("grid-sliding-20x20.json");
    grid.patterns.at(0).channel_long_side = presets::ChannelSide::Backward;
    design::StrandGraph gg = job::strand_graph(grid);
    auto gr = job::model_options(grid).feature_reach(gg);
    gcode::CompileResult c = job::compile(grid, false);
    ASSERT_EQ(c.toolpath.channels.size(), gg.crossings.size());
    for (std::size_t i = 0; i < gg.crossings.size(); ++i) {
        const int bottom = 1 - gg.crossings[i].slider;
        EXPECT_GT(gr[i].back[bottom], gr[i].fwd[bottom]) << i;
    }
    // In the G-code: the foot farther from the apex lies against the bottom strand's direction
    // (the design is translated onto the bed, not turned).
    for (const gcode::ChannelGeometry& ch : c.toolpath.channels) {
        auto it = std::find_if(gg.crossings.begin(), gg.crossings.end(),
                               [&](const auto& x) { return x.id == ch.crossing_id; });
        ASSERT_NE(it, gg.crossings.end());
        const int bottom = 1 - it->slider;
        const Vec2 t = gg.strands[it->strand[bottom]].tangent_at(it->s[bottom]);
        const Vec2 apex{ch.apex.x, ch.apex.y}, a{ch.start.x, ch.start.y}, b{ch.end.x, ch.end.y};
        const Vec2 far = norm(a - apex) > norm(b - apex) ? a : b;
        EXPECT_LT(dot(far - apex, t), 0) << "crossing " << ch.crossing_id;
    }
    try {
        std::string bad = CHECKER;
        bad.replace(bad.find("\"pitch_mm\""), 0, "\"channel_long_side\": \"left\", ");
        design::parse_design(bad, "bad.json");
        ADD_FAILURE() << "accepted channel_long_side \"left\"";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/patterns/0/channel_long_side"), std::string::npos)
            << e.what();
    }
}

// A column that slides through the channels of rows 1 and 3 and is welded to row 2 comes down
// to the bed for the weld: its ramps catch on rows 1 and 3 once they slide past the plateau
// (the lift margin) and the part of the ramp whose underside is above the bottom strand's top
// (lift_ramp x gap / (gap + h)). With bump_limits the simulator's limit is that printed room,
// not the weld's (off by default: docs/simulation.md).
TEST(SlidingLimits, ABumpTheSliderIsPrintedWithLimitsItsSlide) {
    design::Design d = design::parse_design(
        R"({"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": 3, "columns": 1,
        "pitch_mm": 4, "overhang_mm": 6, "connections": {"default": "sliding",
        "slider": "vertical"}}], "overrides": [{"crossing": 2, "type": "fused"}]})",
        "bump.json");
    design::StrandGraph g = job::strand_graph(d);
    const auto& p = d.presets.process;
    const double room =
        p.lift_margin_mm + p.lift_ramp_mm * p.lift_gap_mm / (p.lift_gap_mm + p.strand_height_mm);
    auto reach = gcode::feature_reach(g, d.presets);
    int bounded = 0;
    for (std::size_t i = 0; i < g.crossings.size(); ++i) {
        const auto& r = reach[i].slide_room;
        if (g.crossings[i].type != design::ConnectionType::Sliding)
            continue;
        // The weld lies above or below along the column: bounded that way only.
        const bool below = r[1] < 1e299;
        EXPECT_NEAR(below ? r[1] : r[0], room, 1e-9) << "crossing " << g.crossings[i].id;
        EXPECT_GT(below ? r[0] : r[1], 1e299);
        ++bounded;
    }
    EXPECT_EQ(bounded, 2);
    // In the simulator: a slide of the room plus a little towards the weld engages the limit;
    // a little less does not. With the weld alone (a uniform gap of the strand width) neither.
    const sim::Section sec = job::section(d.presets);
    auto limit_energy = [&](const sim::ModelOptions& mo, double beyond) {
        auto net = sim::build_patch_model(g, sec, mo);
        double largest = 0;
        for (std::size_t s = 0; s < net->slides().size(); ++s) {
            const int ci = net->slides()[s].crossing;
            const double toward =
                reach[static_cast<std::size_t>(ci)].slide_room[1] < 1e299 ? 1 : -1;
            std::vector<double> q = net->state();
            q[static_cast<std::size_t>(net->dof_slide(static_cast<int>(s)))] =
                toward * (room + beyond);
            largest =
                std::max(largest, net->energy_by_term(q)[static_cast<int>(sim::Term::SlideLimit)]);
        }
        return largest;
    };
    sim::ModelOptions catching = job::model_options(d);
    catching.bump_limits = true;
    EXPECT_GT(limit_energy(catching, 0.05), 0.0);
    EXPECT_EQ(limit_energy(catching, -0.05), 0.0);
    // By default (and with a uniform gap of the strand width) only the weld stops it.
    EXPECT_EQ(limit_energy(job::model_options(d), 0.05), 0.0);
    EXPECT_EQ(limit_energy(job::model_options(d, 0.5), 0.05), 0.0);
}

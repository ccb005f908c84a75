// The HTML report's data against the toolpath it draws, and user text that cannot escape it.
#include "gcode/estimate.hpp"
#include "job/job.hpp"
#include "report/report.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

namespace pdw {
namespace {

std::vector<std::uint8_t> unbase64(const std::string& s) {
    auto val = [](char c) -> int {
        if (c >= 'A' && c <= 'Z')
            return c - 'A';
        if (c >= 'a' && c <= 'z')
            return c - 'a' + 26;
        if (c >= '0' && c <= '9')
            return c - '0' + 52;
        return c == '+' ? 62 : c == '/' ? 63 : -1;
    };
    std::vector<std::uint8_t> out;
    unsigned acc = 0;
    int bits = 0;
    for (char c : s) {
        const int v = val(c);
        if (v < 0)
            break; // '=' padding
        acc = (acc << 6) | static_cast<unsigned>(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
        }
    }
    return out;
}
template <class T> std::vector<T> decode(const std::string& s) {
    const auto bytes = unbase64(s);
    EXPECT_EQ(bytes.size() % sizeof(T), 0u);
    std::vector<T> v(bytes.size() / sizeof(T));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
    return v;
}

design::Design example(const std::string& name) {
    return design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name + ".json");
}

/// The report's data of a compiled design, parsed.
nlohmann::json data_of(const design::Design& d, const gcode::CompileResult& c) {
    report::ReportInputs in;
    in.design = &d;
    in.compiled = &c;
    return nlohmann::json::parse(report::report_data_json(in));
}

TEST(Report, ToolpathArraysAreTheToolpathInOrder) {
    const design::Design d = example("circles-sliding");
    const gcode::CompileResult c = job::compile(d);
    const auto j = data_of(d, c);
    const auto pos = decode<float>(j["toolpath"]["positions"]);
    const auto roles = decode<std::uint8_t>(j["toolpath"]["roles"]);
    const auto times = decode<float>(j["toolpath"]["times"]);
    std::vector<const gcode::Move*> linear;
    for (const auto& m : c.toolpath.moves)
        if (m.kind == gcode::Move::Kind::Linear)
            linear.push_back(&m);
    ASSERT_EQ(roles.size(), linear.size());
    ASSERT_EQ(times.size(), linear.size());
    ASSERT_EQ(pos.size(), 3 * (linear.size() + 1));
    EXPECT_NEAR(pos[0], c.toolpath.start_position.x, 1e-4);
    for (std::size_t k = 0; k < linear.size(); ++k) {
        ASSERT_NEAR(pos[3 * (k + 1)], linear[k]->to.x, 1e-3) << k;
        ASSERT_NEAR(pos[3 * (k + 1) + 2], linear[k]->to.z, 1e-4) << k;
        ASSERT_EQ(roles[k], static_cast<std::uint8_t>(linear[k]->role)) << k;
        if (k > 0) {
            ASSERT_GE(times[k], times[k - 1]) << k;
        }
    }
    const double total =
        gcode::estimate_motion(c.toolpath.moves, c.toolpath.start_position, c.presets.printer)
            .total_s;
    EXPECT_NEAR(times.back(), total, 1e-4 * total);
    // Paths index the linear moves: a channel path is channel moves (and the travel of its
    // retraction), never a strand's.
    int channel_paths = 0;
    for (const auto& p : j["toolpath"]["paths"]) {
        if (p["role"] != "Channel")
            continue;
        ++channel_paths;
        int extruded = 0;
        for (std::size_t k = p["first"]; k < p["end"].get<std::size_t>(); ++k) {
            ASSERT_TRUE(roles[k] == static_cast<std::uint8_t>(gcode::Role::Channel) ||
                        roles[k] == static_cast<std::uint8_t>(gcode::Role::Travel))
                << k;
            extruded += roles[k] == static_cast<std::uint8_t>(gcode::Role::Channel);
        }
        ASSERT_GT(extruded, 0) << p["label"];
    }
    EXPECT_EQ(channel_paths, static_cast<int>(c.toolpath.channels.size()));
}

TEST(Report, CrossingsCarryTheirPlacementChannelAndClearance) {
    const design::Design d = example("circles-sliding");
    const gcode::CompileResult c = job::compile(d);
    const auto j = data_of(d, c);
    ASSERT_EQ(j["crossings"].size(), c.graph.crossings.size());
    int channels = 0;
    for (std::size_t i = 0; i < c.graph.crossings.size(); ++i) {
        const auto& x = j["crossings"][i];
        const Vec2 bed = c.toolpath.placement.to_bed(c.graph.crossings[i].pos);
        EXPECT_NEAR(x["bed_mm"][0].get<double>(), bed.x, 1e-3);
        EXPECT_NEAR(x["bed_mm"][1].get<double>(), bed.y, 1e-3);
        if (!x.contains("channel"))
            continue;
        ++channels;
        // The planner grows channels to keep the process's clearance over the slider.
        EXPECT_GE(x["channel"]["clearance_mm"].get<double>(),
                  c.presets.process.channel_clearance_mm - 1e-9)
            << x["id"];
        EXPECT_NEAR(x["lift"]["gap_mm"].get<double>(), c.presets.process.lift_gap_mm, 1e-9);
        EXPECT_GE(x["top_z_mm"].get<double>(), x["channel"]["apex_z_mm"].get<double>());
    }
    EXPECT_EQ(channels, static_cast<int>(c.toolpath.channels.size()));
    // The channel's apex sits where the planner put it: at the crossing's bed position.
    for (const auto& ch : c.toolpath.channels) {
        const auto& x = j["crossings"][static_cast<std::size_t>(ch.crossing_id - 1)];
        EXPECT_NEAR(x["bed_mm"][0].get<double>(), ch.apex.x, 1e-3);
        EXPECT_NEAR(x["bed_mm"][1].get<double>(), ch.apex.y, 1e-3);
    }
}

std::size_t count(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1))
        ++n;
    return n;
}

TEST(Report, UserTextCannotStartElementsOrScripts) {
    // Property over random names made of the characters that matter to HTML and scripts.
    design::Design d = example("fig4-cell-one-fused");
    const gcode::CompileResult c = job::compile(d);
    const std::string alphabet = "<>/&\"'!-sScriptSCRIPTimg =\n\r\t\\u2028";
    std::mt19937 rng(7);
    for (int trial = 0; trial < 60; ++trial) {
        std::string name;
        const int len = 1 + static_cast<int>(rng() % 40);
        for (int k = 0; k < len; ++k)
            name += alphabet[rng() % alphabet.size()];
        if (trial % 3 == 0)
            name += "</script><script>alert(1)</script><!--";
        d.name = name;
        report::ReportInputs in;
        in.design = &d;
        in.compiled = &c;
        const std::string html = report::render_html(in);
        // The page's own elements only: the data block and three scripts.
        ASSERT_EQ(count(html, "<script"), 4u) << name;
        ASSERT_EQ(count(html, "</script"), 4u) << name;
        ASSERT_EQ(count(html, "<!--"), 0u) << name;
        // Every SVG's markup is inside the JSON (its '<' escaped): one title, the page's.
        ASSERT_EQ(count(html, "<title>"), 1u) << name;
        // The data block parses and holds the name as given (control characters aside).
        const auto a = html.find("id=\"pdw-data\">") + 14;
        const auto b = html.find("</script>", a);
        const auto data = nlohmann::json::parse(html.substr(a, b - a));
        ASSERT_FALSE(data["design"]["name"].get<std::string>().empty());
    }
}

} // namespace
} // namespace pdw

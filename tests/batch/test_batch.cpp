#include "batch/batch.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "gcode/lint.hpp"
#include "support/gcode_model.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <set>
#include <sstream>

using namespace pdw;
using namespace pdw::batch;
namespace fs = std::filesystem;

namespace {

std::string sweep_path() {
    return std::string(PDWCAM_SOURCE_DIR) + "/examples/sweeps/fig4-all-cells.json";
}

fs::path fresh_dir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("pdwcam_test_batch_" + name);
    fs::remove_all(d);
    return d;
}

BatchResult run(const Sweep& s, const fs::path& dir, bool plates, int shard = 0, int shards = 1) {
    BatchOptions o;
    o.out_dir = dir.string();
    o.plates = plates;
    o.jobs = 2;
    o.shard_index = shard;
    o.shard_count = shards;
    return run_batch(s, o, [](const std::string&) {});
}

gcode::LintReport lint(const std::string& text) {
    gcode::LintOptions o;
    o.printer = presets::PresetLibrary::printer("\"prusa-mk3s\"", "t", "", "");
    o.material = presets::PresetLibrary::material("\"pla\"", "t", "", "");
    std::istringstream in(text);
    return gcode::lint_stream(in, o);
}

} // namespace

TEST(Batch, EveryCombinationOfATwoByTwoCellGivesADistinctFile) {
    Sweep s = load_sweep(sweep_path());
    fs::path dir = fresh_dir("cells");
    BatchResult r = run(s, dir, false);
    ASSERT_EQ(r.variants.size(), 16u);
    std::set<std::string> names, contents;
    for (const auto& v : r.variants) {
        ASSERT_TRUE(v.ok) << v.error;
        EXPECT_LE(v.file.size(), 52u) << v.file;
        EXPECT_EQ(v.file.substr(v.file.size() - 6), ".gcode");
        names.insert(v.file);
        std::string text = read_file((dir / v.file).string());
        contents.insert(text.substr(text.find("; --- pdwcam toolpath ---")));
        EXPECT_EQ(v.lint.errors, 0u) << v.file;
        EXPECT_EQ(v.lint.warnings, 0u) << v.file << " (pla's 180 C is deliberate: no W001)";
    }
    EXPECT_EQ(names.size(), 16u);
    EXPECT_EQ(contents.size(), 16u);
    // A rerun gives identical files.
    fs::path again = fresh_dir("cells_again");
    run(s, again, false);
    for (const auto& v : r.variants)
        EXPECT_EQ(read_file((dir / v.file).string()), read_file((again / v.file).string()))
            << v.file;
    fs::remove_all(dir);
    fs::remove_all(again);
}

TEST(Batch, PlatesKeepPartsApartOnTheBedAndLintClean) {
    Sweep s = load_sweep(sweep_path());
    fs::path dir = fresh_dir("plates");
    BatchResult r = run(s, dir, true);
    ASSERT_FALSE(r.plates.empty());
    std::size_t parts = 0;
    for (const auto& p : r.plates) {
        parts += p.parts.size();
        std::string text = read_file((dir / p.file).string());
        gcode::LintReport lr = lint(text);
        EXPECT_EQ(lr.errors, 0u) << p.file << "\n" << gcode::format_lint_text(lr, p.file, 5);
        EXPECT_EQ(lr.warnings, 1u) << p.file;
        // Extrusion boxes per object (between M486 S<id> and M486 S-1) are disjoint, >= 6 mm apart.
        test::ParsedGcode g = test::parse_gcode(text);
        std::map<int, Box2> boxes;
        int object = -1;
        std::size_t mi = 0;
        for (std::size_t ln = 0; ln < g.lines.size(); ++ln) {
            const std::string& l = g.lines[ln];
            if (l.rfind("M486 S", 0) == 0)
                object = std::atoi(l.c_str() + 6);
            while (mi < g.moves.size() && g.moves[mi].line == static_cast<int>(ln + 1)) {
                const auto& m = g.moves[mi++];
                if (object >= 0 && m.e > 0 && (m.x != m.x0 || m.y != m.y0)) {
                    auto [it, fresh] = boxes.try_emplace(object, Box2::empty());
                    it->second.expand({m.x0, m.y0});
                    it->second.expand({m.x, m.y});
                }
            }
        }
        ASSERT_EQ(boxes.size(), p.parts.size());
        for (auto a = boxes.begin(); a != boxes.end(); ++a) {
            EXPECT_GE(a->second.x_min, 0.25);
            EXPECT_LE(a->second.x_max, 249.75);
            EXPECT_GE(a->second.y_min, 0.25);
            EXPECT_LE(a->second.y_max, 209.75);
            for (auto b = std::next(a); b != boxes.end(); ++b) {
                double gap = std::max(
                    {b->second.x_min - a->second.x_max, a->second.x_min - b->second.x_max,
                     b->second.y_min - a->second.y_max, a->second.y_min - b->second.y_max});
                EXPECT_GE(gap, 6.0 + 0.5 - 1e-3) << "objects " << a->first << " and " << b->first;
            }
        }
        EXPECT_NE(text.find("; printing object"), std::string::npos);
    }
    EXPECT_EQ(parts, 16u);
    fs::remove_all(dir);
}

TEST(Batch, ShardsMergedEqualTheUnshardedRun) {
    Sweep s = load_sweep(sweep_path());
    fs::path all = fresh_dir("all"), s1 = fresh_dir("s1"), s2 = fresh_dir("s2"),
             s3 = fresh_dir("s3");
    BatchResult whole = run(s, all, false);
    std::vector<std::string> manifests;
    int k = 0;
    for (const fs::path& d : {s1, s2, s3}) {
        BatchResult part = run(s, d, false, k++, 3);
        write_file_atomically((d / "manifest.json").string(), manifest_json(part));
        manifests.push_back((d / "manifest.json").string());
    }
    BatchResult merged = merge_manifests(manifests);
    whole.shard = "merged";
    EXPECT_EQ(manifest_csv(merged), manifest_csv(whole));
    for (const auto& v : whole.variants) {
        fs::path shard_dir = std::vector<fs::path>{s1, s2, s3}[v.variant.index % 3];
        EXPECT_EQ(read_file((all / v.file).string()), read_file((shard_dir / v.file).string()));
    }
    EXPECT_THROW(merge_manifests({manifests[0], manifests[0]}), InputError);
    for (const fs::path& d : {all, s1, s2, s3})
        fs::remove_all(d);
}

TEST(Batch, BadVariantsAreReportedWithoutLosingTheGoodOnes) {
    Sweep s = parse_sweep(R"({"pdwcam_sweep": 1, "name": "bad",
        "base": {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 4,
                 "connections": {"default": "sliding"}}]},
        "parameters": [{"path": "/patterns/0/pitch_mm", "values": [4, 1, 5]}]})",
                          "bad.json");
    fs::path dir = fresh_dir("bad");
    BatchResult r = run(s, dir, false);
    ASSERT_EQ(r.variants.size(), 3u);
    EXPECT_TRUE(r.variants[0].ok);
    EXPECT_FALSE(r.variants[1].ok);
    EXPECT_NE(r.variants[1].error.find("too close"), std::string::npos) << r.variants[1].error;
    EXPECT_NE(r.variants[1].error.find("[variant bad_pitch1]"), std::string::npos)
        << r.variants[1].error;
    EXPECT_TRUE(r.variants[2].ok);
    EXPECT_NE(manifest_csv(r).find(",error,"), std::string::npos);
    // An unknown key is reported per variant too, by the design parser.
    Sweep u = parse_sweep(
        R"({"pdwcam_sweep": 1, "base": {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2,
        "columns": 2, "pitch_mm": 4}]}, "parameters": [{"path": "/patterns/0/pich_mm", "values": [4]}]})",
        "u.json");
    BatchResult ur = run(u, dir, false);
    ASSERT_EQ(ur.variants.size(), 1u);
    EXPECT_FALSE(ur.variants[0].ok);
    EXPECT_NE(ur.variants[0].error.find("did you mean \"pitch_mm\""), std::string::npos)
        << ur.variants[0].error;
    fs::remove_all(dir);
}

TEST(Batch, SweepFilesAreValidated) {
    auto err = [](const std::string& text) {
        try {
            parse_sweep(text, "s.json");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    std::string base =
        R"("base": {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4}]})";
    EXPECT_NE(
        err("{\"pdwcam_sweep\": 1, " + base +
            R"(, "parameters": [{"path": "/patterns/0/pitch_mm", "range": {"from": 5, "to": 4, "step": 1}}]})")
            .find("/parameters/0: the parameter has no values"),
        std::string::npos);
    EXPECT_NE(err("{\"pdwcam_sweep\": 1, " + base +
                  R"(, "parameters": [{"path": "/patterns/0/pitch_mm", "values": []}]})")
                  .find("no values"),
              std::string::npos);
    EXPECT_NE(err("{\"pdwcam_sweep\": 1, " + base + R"(, "parameters": [{"path": "pitch"}]})")
                  .find("JSON pointer"),
              std::string::npos);
    EXPECT_NE(err("{\"pdwcam_sweep\": 1, " + base + R"(, "parameters": [], "plate": {}})")
                  .find("did you mean \"plates\""),
              std::string::npos);
    Sweep s = parse_sweep(
        "{\"pdwcam_sweep\": 1, " + base +
            R"(, "parameters": [{"path": "/patterns/0/pitch_mm", "range": {"from": 3, "to": 4, "step": 0.25}}]})",
        "s.json");
    EXPECT_EQ(s.parameters[0].labels, (std::vector<std::string>{"3", "3.25", "3.5", "3.75", "4"}));
    EXPECT_EQ(s.parameters[0].name, "pitch");
}

TEST(Batch, SdCardNamesAreShortStableAndSafe) {
    EXPECT_EQ(sd_card_name("fig4_cellF-S-S-F", 46), "fig4_cellF-S-S-F");
    EXPECT_EQ(sd_card_name("a b/c", 46), "a_b_c");
    std::string long_name(100, 'x');
    std::string a = sd_card_name(long_name, 46), b = sd_card_name(long_name + "y", 46);
    EXPECT_EQ(a.size(), 46u);
    EXPECT_NE(a, b);
    EXPECT_EQ(a, sd_card_name(long_name, 46));
}

// --preview: every 2 x 2 cell gets its predicted stiffness; along the strands all have EA/pitch,
// the all-sliding cell is a mechanism and the all-fused one is not; a shard merge keeps it.
TEST(Batch, PreviewAddsTheStiffnessAndSurvivesAMerge) {
    Sweep s = load_sweep(sweep_path());
    fs::path dir = fresh_dir("preview"), s1 = fresh_dir("preview1"), s2 = fresh_dir("preview2");
    BatchOptions o;
    o.out_dir = dir.string();
    o.preview = true;
    o.jobs = 2;
    BatchResult r = run_batch(s, o, [](const std::string&) {});
    ASSERT_EQ(r.variants.size(), 16u);
    for (const auto& v : r.variants) {
        ASSERT_TRUE(v.stiffness.available) << v.variant.name << ": " << v.stiffness.unit_cell;
        EXPECT_NEAR(v.stiffness.e_max, 171.806, 0.01) << v.variant.name;
        bool all_sliding = v.variant.name.find("S-S-S-S") != std::string::npos;
        bool all_fused = v.variant.name.find("F-F-F-F") != std::string::npos;
        if (all_sliding) {
            EXPECT_TRUE(v.stiffness.mechanism);
        }
        if (all_fused) {
            EXPECT_FALSE(v.stiffness.mechanism);
        }
    }
    std::string csv = manifest_csv(r);
    EXPECT_NE(csv.find("E_min_N_per_mm"), std::string::npos);
    std::vector<std::string> manifests;
    int k = 0;
    for (const fs::path& d : {s1, s2}) {
        BatchOptions so = o;
        so.out_dir = d.string();
        so.shard_index = k++;
        so.shard_count = 2;
        BatchResult part = run_batch(s, so, [](const std::string&) {});
        write_file_atomically((d / "manifest.json").string(), manifest_json(part));
        manifests.push_back((d / "manifest.json").string());
    }
    BatchResult merged = merge_manifests(manifests);
    r.shard = "merged";
    EXPECT_EQ(manifest_csv(merged), csv);
    for (const fs::path& d : {dir, s1, s2})
        fs::remove_all(d);
}

// The manifest is written as variants finish (an interrupted run leaves one); --resume skips
// the variants whose inputs and G-code are unchanged and redoes the others.
TEST(Batch, ManifestAsVariantsFinishAndResume) {
    Sweep s = load_sweep(std::string(PDWCAM_SOURCE_DIR) + "/examples/sweeps/pitch-and-width.json");
    fs::path dir = fresh_dir("resume");
    BatchOptions o;
    o.out_dir = dir.string();
    o.jobs = 1;
    o.manifest_interval_s = 0;     // after every variant
    std::vector<std::size_t> seen; // variants in the manifest when each progress line comes
    BatchResult first = run_batch(s, o, [&](const std::string&) {
        const fs::path m = dir / "manifest.json";
        seen.push_back(fs::exists(m)
                           ? read_manifest(m.string(), read_own_output(m.string())).variants.size()
                           : 0);
    });
    ASSERT_EQ(first.variants.size(), 6u);
    ASSERT_EQ(seen.size(), 6u);
    for (std::size_t k = 0; k < seen.size(); ++k)
        EXPECT_EQ(seen[k], k) << "the manifest holds the variants finished before line " << k;
    write_file_atomically((dir / "manifest.json").string(), manifest_json(first));

    // Unchanged: everything skipped, the manifest entries kept.
    o.resume = true;
    BatchResult again = run_batch(s, o, [](const std::string&) {});
    for (std::size_t k = 0; k < again.variants.size(); ++k) {
        EXPECT_TRUE(again.variants[k].resumed) << again.variants[k].variant.name;
        EXPECT_EQ(again.variants[k].output_hash, first.variants[k].output_hash);
        EXPECT_DOUBLE_EQ(again.variants[k].print_time_s, first.variants[k].print_time_s);
        EXPECT_DOUBLE_EQ(again.variants[k].footprint.x, first.variants[k].footprint.x);
    }
    // Inputs that differ from the manifest's (as after editing the design or a preset file)
    // and a truncated G-code file: those two are redone, the rest skipped.
    again.variants[1].input_hash = "0000000000000000";
    write_file_atomically((dir / "manifest.json").string(), manifest_json(again));
    const std::string f0 = (dir / first.variants[0].file).string();
    const std::string text = read_own_output(f0);
    write_file_atomically(f0, text.substr(0, text.size() / 2));
    BatchResult third = run_batch(s, o, [](const std::string&) {});
    EXPECT_FALSE(third.variants[0].resumed);
    EXPECT_FALSE(third.variants[1].resumed);
    EXPECT_EQ(read_own_output(f0), text) << "the truncated file was rewritten whole";
    for (std::size_t k = 2; k < third.variants.size(); ++k)
        EXPECT_TRUE(third.variants[k].resumed) << third.variants[k].variant.name;
    // Another sweep's manifest: nothing resumed, said so.
    std::vector<std::string> lines;
    Sweep other = s;
    other.name = "other";
    BatchResult fourth = run_batch(other, o, [&](const std::string& l) { lines.push_back(l); });
    for (const auto& v : fourth.variants)
        EXPECT_FALSE(v.resumed);
    ASSERT_FALSE(lines.empty());
    EXPECT_NE(lines[0].find("nothing resumed"), std::string::npos) << lines[0];
    fs::remove_all(dir);
}

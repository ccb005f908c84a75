#include "batch/batch.hpp"

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "design/design.hpp"
#include "gcode/compile.hpp"
#include "gcode/estimate.hpp"
#include "gcode/lint.hpp"
#include "job/job.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

namespace pdw::batch {

namespace fs = std::filesystem;

std::string LintSummary::text() const {
    if (errors == 0 && warnings == 0)
        return "ok";
    std::string ids;
    for (const auto& [rule, n] : rules)
        ids += (ids.empty() ? "" : ", ") + rule;
    std::string s;
    if (errors)
        s = std::to_string(errors) + (errors == 1 ? " error" : " errors");
    if (warnings)
        s += (s.empty() ? "" : ", ") + std::to_string(warnings) +
             (warnings == 1 ? " warning" : " warnings");
    return s + " (" + ids + ")";
}

std::size_t BatchResult::failed() const {
    std::size_t n = 0;
    for (const auto& v : variants)
        n += !v.ok;
    return n;
}

namespace {

std::string variant_file_label(const Sweep& s, const Variant& v) {
    return s.base_file + " [variant " + v.name + "]";
}

LintSummary summary_of(const gcode::LintReport& r) {
    LintSummary s;
    s.errors = r.errors;
    s.warnings = r.warnings;
    s.rules = r.count_by_rule;
    return s;
}

/// Compiles one variant, optionally at a given bed position.
gcode::CompileResult compile_variant(const Sweep& s, const Variant& v, const Vec2* centre,
                                     const design::PresetChoice& choice) {
    design::Design d = design::parse_design(v.design_json, variant_file_label(s, v), choice);
    if (centre)
        d.placement.center_mm = *centre;
    return job::compile(d);
}

// Small-strain homogenisation of the variant's periodic cell (the same as `pdwcam preview`).
StiffnessSummary preview_variant(const Sweep& s, const Variant& v,
                                 const design::PresetChoice& choice) {
    StiffnessSummary out;
    design::Design d = design::parse_design(v.design_json, variant_file_label(s, v), choice);
    std::string why;
    if (!sim::find_unit_cell(d, &why)) {
        out.unit_cell = "not periodic: " + why;
        return out;
    }
    sim::HomogenizationResult h = job::preview(d, {});
    out.available = h.converged;
    out.unit_cell = h.converged ? h.cell.description() : h.reason;
    out.e_min = h.e_min();
    out.e_max = h.e_max();
    out.e_min_theta_deg = h.theta_of_e_min();
    out.e_max_theta_deg = h.theta_of_e_max();
    out.nu_min = 1e300;
    out.nu_max = -1e300;
    for (const auto& smp : h.samples)
        if (smp.converged) {
            out.nu_min = std::min(out.nu_min, smp.nu);
            out.nu_max = std::max(out.nu_max, smp.nu);
        }
    out.mechanism = !h.mechanisms_deg.empty();
    return out;
}

template <class F> void parallel_for(std::size_t n, int jobs, F&& f) {
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        for (std::size_t i = next++; i < n; i = next++)
            f(i);
    };
    std::vector<std::thread> pool;
    for (int j = 1; j < std::max(1, jobs); ++j)
        pool.emplace_back(worker);
    worker();
    for (auto& t : pool)
        t.join();
}

} // namespace

BatchResult run_batch(const Sweep& sweep, const BatchOptions& opt,
                      const std::function<void(const std::string&)>& progress) {
    BatchResult res;
    res.sweep_name = sweep.name;
    res.shard = std::to_string(opt.shard_index + 1) + "/" + std::to_string(opt.shard_count);
    res.preview = opt.preview;
    for (const auto& p : sweep.parameters)
        res.parameter_names.push_back(p.name);
    for (auto& v : expand(sweep))
        if (static_cast<int>(v.index % static_cast<std::size_t>(opt.shard_count)) ==
            opt.shard_index) {
            VariantResult r;
            r.variant = std::move(v);
            res.variants.push_back(std::move(r));
        }
    std::error_code ec;
    fs::create_directories(opt.out_dir, ec);
    if (ec)
        throw IoError("cannot create " + opt.out_dir + ": " + ec.message());

    // --resume: what the previous run of this sweep into this directory did.
    const std::string manifest_path = (fs::path(opt.out_dir) / "manifest.json").string();
    std::map<std::string, VariantResult> previous;
    if (opt.resume && fs::exists(manifest_path)) {
        try {
            BatchResult prev = read_manifest(manifest_path, read_own_output(manifest_path));
            if (prev.sweep_name == sweep.name)
                for (auto& v : prev.variants)
                    previous.emplace(v.variant.name, std::move(v));
            else
                progress("note  " + manifest_path + " is of sweep \"" + prev.sweep_name +
                         "\": nothing resumed");
        } catch (const Error& e) {
            progress(std::string("note  previous manifest not used: ") + e.what());
        }
    }

    std::mutex mu;
    std::vector<presets::PresetSet> presets(res.variants.size());
    std::vector<char> done(res.variants.size(), 0);
    auto last_write = std::chrono::steady_clock::now();
    // The manifest of the variants finished so far (called with `mu` held).
    auto write_partial_manifest = [&] {
        BatchResult part;
        part.sweep_name = res.sweep_name;
        part.shard = res.shard;
        part.preview = res.preview;
        part.parameter_names = res.parameter_names;
        for (std::size_t k = 0; k < res.variants.size(); ++k)
            if (done[k])
                part.variants.push_back(res.variants[k]);
        write_file_atomically(manifest_path, manifest_json(part));
        write_file_atomically((fs::path(opt.out_dir) / "manifest.csv").string(),
                              manifest_csv(part));
    };
    parallel_for(res.variants.size(), opt.jobs, [&](std::size_t i) {
        VariantResult& r = res.variants[i];
        bool skipped = false;
        std::optional<design::Design> d;
        try {
            if (!r.variant.error.empty())
                throw InputError("", "", r.variant.error);
            d = design::parse_design(r.variant.design_json, variant_file_label(sweep, r.variant),
                                     opt.presets);
            presets[i] = d->presets;
            r.input_hash = content_hash(std::string("pdwcam " PDWCAM_VERSION "\n") +
                                        (opt.preview ? "preview\n" : "") + r.variant.design_json +
                                        "\n" + presets::describe(d->presets));
            if (auto it = previous.find(r.variant.name); it != previous.end()) {
                const VariantResult& pv = it->second;
                const bool same = pv.ok && pv.input_hash == r.input_hash;
                const bool intact =
                    !opt.variant_files ||
                    (!pv.file.empty() && !pv.output_hash.empty() &&
                     fs::is_regular_file(fs::path(opt.out_dir) / pv.file) &&
                     content_hash(read_own_output((fs::path(opt.out_dir) / pv.file).string())) ==
                         pv.output_hash);
                if (same && intact) {
                    Variant v = std::move(r.variant);
                    r = pv;
                    r.variant = std::move(v);
                    r.plate.clear();
                    r.resumed = skipped = true;
                }
            }
        } catch (const std::exception& e) {
            r.ok = false;
            r.error = e.what();
        }
        if (skipped || !r.error.empty()) {
            std::lock_guard<std::mutex> lock(mu);
            done[i] = 1;
            progress(skipped ? "skip  " + r.variant.name + "  unchanged since the last run"
                             : "FAIL  " + r.variant.name + ": " + r.error);
            return;
        }
        try {
            gcode::CompileResult c = job::compile(*d);
            const Box2& b = c.toolpath.extrusion_bounds;
            double w = c.presets.process.strand_width_mm;
            r.footprint = {b.x_max - b.x_min + w, b.y_max - b.y_min + w};
            r.print_time_s = c.gcode.motion_time_s;
            r.filament_mm = c.gcode.filament_mm;
            r.filament_g = c.gcode.filament_g;
            // The main job's own lint of this G-code (no errors by then: it would have thrown).
            r.lint = summary_of(c.gcode.lint);
            if (opt.preview)
                r.stiffness = preview_variant(sweep, r.variant, opt.presets);
            if (opt.variant_files) {
                r.file = r.variant.name + ".gcode";
                write_file_atomically((fs::path(opt.out_dir) / r.file).string(), c.gcode.text);
                r.output_hash = content_hash(c.gcode.text);
            }
            r.ok = true;
        } catch (const std::exception& e) {
            r.ok = false;
            r.error = e.what();
        }
        std::lock_guard<std::mutex> lock(mu);
        done[i] = 1;
        progress(r.ok ? "ok    " + r.variant.name + "  " + gcode::format_duration(r.print_time_s) +
                            ", " + format_fixed(r.filament_g, 2) + " g, lint " + r.lint.text()
                      : "FAIL  " + r.variant.name + ": " + r.error);
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_write).count() >= opt.manifest_interval_s) {
            write_partial_manifest();
            last_write = now;
        }
    });

    if (opt.plates) {
        std::vector<std::size_t> ok;
        std::vector<Vec2> sizes;
        for (std::size_t i = 0; i < res.variants.size(); ++i)
            if (res.variants[i].ok) {
                ok.push_back(i);
                sizes.push_back(res.variants[i].footprint);
            }
        if (!ok.empty()) {
            const presets::PresetSet& ps0 = presets[ok[0]];
            PlateLayout layout = pack_plates(sizes, ps0.printer, sweep.plate_spacing_mm);
            for (std::size_t u : layout.unplaceable)
                progress("note  " + res.variants[ok[u]].variant.name +
                         " is larger than a plate; printed alone only");
            std::string shard = opt.shard_count > 1 ? "-s" + std::to_string(opt.shard_index + 1) +
                                                          "of" + std::to_string(opt.shard_count)
                                                    : "";
            for (std::size_t pi = 0; pi < layout.plates.size(); ++pi) {
                const auto& slots = layout.plates[pi];
                std::vector<gcode::CompileResult> placed(slots.size());
                bool plate_ok = true;
                for (std::size_t k = 0; k < slots.size(); ++k) {
                    const VariantResult& vr = res.variants[ok[slots[k].part]];
                    placed[k] = compile_variant(sweep, vr.variant, &slots[k].centre, opt.presets);
                    // All parts of a plate must share the printer and process.
                    plate_ok = plate_ok && placed[k].presets.printer.name == ps0.printer.name &&
                               placed[k].presets.process.name == placed[0].presets.process.name;
                }
                if (!plate_ok)
                    throw InputError(sweep.file, "",
                                     "variants of one plate use different printers or processes");
                std::vector<PlatePart> parts;
                for (std::size_t k = 0; k < slots.size(); ++k)
                    parts.push_back(
                        {res.variants[ok[slots[k].part]].variant.name, &placed[k].toolpath});
                gcode::Toolpath tp = stitch_plate(parts, opt.order, placed[0].presets.process);
                gcode::JobInfo job;
                job.design_name = sweep.name + " plate " + std::to_string(pi + 1) + " (" +
                                  std::to_string(slots.size()) + " parts)";
                job.design_file = fs::path(sweep.file).filename().string();
                for (const auto& c : placed) {
                    job.strands += static_cast<int>(c.graph.strands.size());
                    job.crossings += static_cast<int>(c.graph.crossings.size());
                    for (const auto& x : c.graph.crossings)
                        (x.type == design::ConnectionType::Fused ? job.fused : job.sliding)++;
                }
                gcode::WriteResult w = gcode::write_gcode(tp, placed[0].presets, job);
                PlateResult pr;
                pr.file = sd_card_name(sweep.name + shard + "-plate" + std::to_string(pi + 1), 46) +
                          ".gcode";
                for (const auto& p : parts)
                    pr.parts.push_back(p.name);
                pr.print_time_s = w.motion_time_s;
                pr.filament_mm = w.filament_mm;
                pr.filament_g = w.filament_g;
                pr.lint = summary_of(w.lint); // the writer's lint of the plate
                write_file_atomically((fs::path(opt.out_dir) / pr.file).string(), w.text);
                for (const auto& s : slots)
                    res.variants[ok[s.part]].plate = pr.file;
                progress("plate " + pr.file + ": " + std::to_string(slots.size()) + " parts, " +
                         gcode::format_duration(pr.print_time_s) + ", lint " + pr.lint.text());
                res.plates.push_back(std::move(pr));
            }
        }
    }
    return res;
}

} // namespace pdw::batch

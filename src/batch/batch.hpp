#pragma once
// `pdwcam batch`: every variant of a sweep compiled, plated, linted and listed in a manifest.

#include "batch/plate.hpp"
#include "batch/sweep.hpp"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace pdw::batch {

struct BatchOptions {
    std::string out_dir;
    int jobs = 1;
    int shard_index = 0, shard_count = 1; ///< run variants with index % count == index
    bool variant_files = true;            ///< one G-code per variant
    bool plates = false;                  ///< plates of several variants
    PlateOrder order = PlateOrder::Sequential;
    bool preview = false; ///< predicted stiffness (small-strain homogenisation) per variant
    /// Skip variants whose entry in out_dir/manifest.json is ok, whose inputs (design, resolved
    /// presets, pdwcam version, --preview) are unchanged and whose G-code file is complete and
    /// unchanged (its content hash); their manifest entries are kept.
    bool resume = false;
    /// While variants finish, out_dir/manifest.{json,csv} is rewritten with the finished ones
    /// at most this often (an interrupted run leaves a manifest of what it did; 0: after each).
    double manifest_interval_s = 1.0;
    /// --printer / --material / --process: replace every variant's own presets.
    design::PresetChoice presets;
};

/// The predicted stiffness of a variant (`--preview`).
struct StiffnessSummary {
    bool available = false;
    std::string unit_cell; ///< or why there is no prediction
    double e_min = 0, e_min_theta_deg = 0, e_max = 0, e_max_theta_deg = 0; ///< N/mm
    double nu_min = 0, nu_max = 0;
    bool mechanism = false; ///< a zero-stiffness direction
};

struct LintSummary {
    std::uint64_t errors = 0, warnings = 0;
    std::map<std::string, std::uint64_t> rules;
    std::string text() const; ///< "ok", "1 warning (W001)", "2 errors (E002, E016)"
};

struct VariantResult {
    Variant variant;
    bool ok = false;
    std::string error;
    std::string file;  ///< relative to the output directory ("" when not written)
    std::string plate; ///< plate file it is on ("" when none)
    double print_time_s = 0, filament_mm = 0, filament_g = 0;
    LintSummary lint;
    Vec2 footprint; ///< mm, strand width included
    StiffnessSummary stiffness;
    std::string input_hash;  ///< of the variant's design, resolved presets, version, options
    std::string output_hash; ///< of its G-code file ("" when none was written)
    bool resumed = false;    ///< taken from the previous manifest (--resume), not recompiled
};

struct PlateResult {
    std::string file;
    std::vector<std::string> parts;
    double print_time_s = 0, filament_mm = 0, filament_g = 0;
    LintSummary lint;
};

struct BatchResult {
    std::string sweep_name, shard;
    std::vector<std::string> parameter_names;
    std::vector<VariantResult> variants; ///< in sweep order
    std::vector<PlateResult> plates;
    bool preview = false;
    std::size_t failed() const;
};

/// Runs the sweep. Files go to options.out_dir (created), the manifest of finished variants
/// too while it runs (the caller writes the final one). `progress` gets one line per variant.
BatchResult run_batch(const Sweep& sweep, const BatchOptions& options,
                      const std::function<void(const std::string&)>& progress);

std::string manifest_csv(const BatchResult& r);
std::string manifest_json(const BatchResult& r);

/// Merges shard manifests (JSON) into one result, variants in sweep order. Throws InputError
/// when they come from different sweeps or overlap.
BatchResult merge_manifests(const std::vector<std::string>& manifest_files);
/// The same over (file name, JSON text) pairs; read_manifest for one.
BatchResult merge_manifest_texts(const std::vector<std::pair<std::string, std::string>>& texts);
BatchResult read_manifest(const std::string& file, const std::string& text);

} // namespace pdw::batch

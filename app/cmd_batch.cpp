// `pdwcam batch` and `pdwcam batch-merge`: sweeps of variants, plates, manifests.
#include "batch/batch.hpp"
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace pdw::app {

namespace {

struct BatchArgs {
    std::string sweep, out, json, shard = "1/1", order = "sequential";
    int jobs = 1;
    bool plates = false, plates_only = false, preview = false, quiet = false, resume = false;
    design::PresetChoice presets;
};

int run_batch(const BatchArgs& a) {
    batch::BatchOptions o;
    o.out_dir = a.out.empty() ? "prints" : a.out;
    o.jobs = std::max(1, a.jobs);
    if (!parse_shard(a.shard, o.shard_index, o.shard_count))
        throw InputError("--shard", "", "expected i/N with 1 <= i <= N, got \"" + a.shard + "\"");
    o.plates = a.plates || a.plates_only;
    o.preview = a.preview;
    o.variant_files = !a.plates_only;
    o.resume = a.resume;
    o.presets = a.presets;
    o.order = a.order == "together" ? batch::PlateOrder::Together : batch::PlateOrder::Sequential;
    batch::Sweep sweep = batch::load_sweep(a.sweep);
    batch::BatchResult r = batch::run_batch(sweep, o, [&](const std::string& line) {
        if (!a.quiet)
            std::printf("%s\n", line.c_str());
    });
    const std::string manifest = batch::manifest_json(r);
    write_file_atomically(o.out_dir + "/manifest.json", manifest);
    write_file_atomically(o.out_dir + "/manifest.csv", batch::manifest_csv(r));
    if (!a.json.empty())
        write_file_atomically(a.json, manifest);
    std::size_t resumed = 0;
    for (const auto& v : r.variants)
        resumed += v.resumed;
    std::printf("%s: %zu variants (%zu failed%s), %zu plates; manifest in "
                "%s/manifest.{json,csv}\n",
                sweep.name.c_str(), r.variants.size(), r.failed(),
                a.resume ? (", " + std::to_string(resumed) + " unchanged, skipped").c_str() : "",
                r.plates.size(), o.out_dir.c_str());
    return r.failed() > 0 ? 2 : 0;
}

int run_merge(const std::vector<std::string>& files, const std::string& out,
              const std::string& json) {
    batch::BatchResult r = batch::merge_manifests(files);
    std::string dir = out.empty() ? "." : out;
    std::filesystem::create_directories(dir);
    const std::string manifest = batch::manifest_json(r);
    write_file_atomically(dir + "/manifest.json", manifest);
    if (!json.empty())
        write_file_atomically(json, manifest);
    write_file_atomically(dir + "/manifest.csv", batch::manifest_csv(r));
    std::printf("%s: %zu variants from %zu manifests -> %s/manifest.{json,csv}\n",
                r.sweep_name.c_str(), r.variants.size(), files.size(), dir.c_str());
    return r.failed() > 0 ? 2 : 0;
}

} // namespace

Command add_batch(CLI::App& app) {
    auto a = std::make_shared<BatchArgs>();
    CLI::App* sub = app.add_subcommand(
        "batch", "Compile every variant of a sweep: G-code per variant, plates, and a manifest");
    sub->add_option("sweep", a->sweep, "Sweep file (JSON)")->required();
    sub->add_option("-o,--output", a->out, "Output directory (default: prints)");
    sub->add_option("--json", a->json,
                    "Also write the manifest (as the directory's manifest.json) to this file");
    sub->add_option("-j,--jobs", a->jobs, "Variants compiled in parallel (default 1)");
    sub->add_option("--shard", a->shard, "Run shard i of N (i/N), e.g. $SLURM_ARRAY_TASK_ID/N");
    sub->add_flag("--plates", a->plates, "Also arrange the variants on plates (several per bed)");
    sub->add_flag("--plates-only", a->plates_only, "Write plates but no per-variant files");
    sub->add_option("--order", a->order,
                    "Plate printing order: sequential (part after part) or together (all bottom "
                    "strands, then lifted, then channels)")
        ->check(CLI::IsMember({"sequential", "together"}));
    sub->add_flag("--preview", a->preview, "Add the predicted stiffness to the manifest");
    sub->add_flag("--resume", a->resume,
                  "Skip variants whose G-code in the output directory is complete and unchanged "
                  "and whose design and presets are unchanged since the manifest there was "
                  "written (the manifest is rewritten as variants finish, so an interrupted run "
                  "resumes where it stopped)");
    sub->add_flag("-q,--quiet", a->quiet, "Only the summary line");
    add_preset_options(sub, a->presets);
    return {sub, [a] { return run_batch(*a); }};
}

Command add_batch_merge(CLI::App& app) {
    struct Args {
        std::vector<std::string> files;
        std::string out, json;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand("batch-merge", "Merge the manifests of batch shards");
    sub->add_option("manifests", a->files, "manifest.json files of the shards")->required();
    sub->add_option("-o,--output", a->out, "Directory for the merged manifest.{json,csv}");
    sub->add_option("--json", a->json, "Also write the merged manifest to this file");
    return {sub, [a] { return run_merge(a->files, a->out, a->json); }};
}

} // namespace pdw::app

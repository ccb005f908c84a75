// `pdwcam inverse`: from a target stiffness to a printable weave (docs/inverse.md).
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "inverse/inverse.hpp"
#include "job/job.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace pdw::app {

namespace {

struct InverseArgs {
    std::string target, out, gcode, json, csv, svg, shard;
    std::vector<std::string> merge;
    int top = 10, jobs = 0;
    bool quiet = false;
};

int run_inverse(const InverseArgs& a) {
    inverse::Target t = inverse::load_target(a.target);
    inverse::Options o;
    o.threads = a.jobs;
    if (!a.quiet)
        o.say = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    if (!a.shard.empty()) {
        if (!parse_shard(a.shard, o.shard_index, o.shard_count))
            throw InputError("--shard", "",
                             "expected i/N with 1 <= i <= N, got \"" + a.shard + "\"");
        if (a.json.empty())
            throw InputError("--shard", "",
                             "a shard writes its screened candidates to --json "
                             "(for `pdwcam inverse TARGET --merge ...`)");
        for (const auto& [opt, v] : {std::pair<const char*, const std::string&>{"-o", a.out},
                                     {"--gcode", a.gcode},
                                     {"--csv", a.csv},
                                     {"--svg", a.svg}})
            if (!v.empty())
                throw InputError(opt, "",
                                 "a shard only screens; the design, G-code and plots "
                                 "come from --merge");
        if (!a.merge.empty())
            throw InputError("--shard", "", "--shard and --merge are different steps");
        o.sharded = true;
        inverse::Result r = inverse::screen(t, o);
        write_outputs({{a.json, [&] { return inverse::ranked_json(t, r, r.ranked.size()); }}},
                      a.quiet);
        if (!a.quiet)
            std::printf("%s: shard %s screened %zu candidates in %.2f s\n", t.name.c_str(),
                        a.shard.c_str(), r.summary.evaluations, r.summary.screen_seconds);
        return 0;
    }
    inverse::Result r;
    if (!a.merge.empty()) {
        std::vector<std::string> texts;
        for (const auto& f : a.merge)
            texts.push_back(read_file(f));
        r = inverse::merge_shards(t, texts, a.merge);
    } else {
        r = inverse::screen(t, o);
    }
    inverse::verify(t, r, o);
    if (r.ranked.empty() || !r.ranked.front().verified) {
        std::fprintf(stderr,
                     "pdwcam: inverse: %s: no candidate the fabrication planner accepts among "
                     "the %zu screened (%zu refused; no files written)\n",
                     t.name.c_str(), r.summary.evaluations, r.summary.refused);
        return 1;
    }
    const std::string out = a.out.empty() ? default_output(a.target, ".best.json") : a.out;
    const inverse::Candidate& best = r.ranked.front();
    const std::string design = inverse::design_json(t, r, best);
    std::vector<std::pair<std::string, std::function<std::string()>>> files = {
        {out, [&] { return design; }},
        {a.gcode,
         [&] {
             // As `pdwcam OUT -o ...` will read it (the file name is in the header).
             design::Design d = design::parse_design(design, out);
             return job::compile(d).gcode.text;
         }},
        {a.json, [&] { return inverse::ranked_json(t, r, static_cast<std::size_t>(a.top)); }},
        {a.csv, [&] { return inverse::ranked_csv(t, r, static_cast<std::size_t>(a.top)); }},
        {a.svg, [&] { return inverse::polar_svg(t, r, static_cast<std::size_t>(a.top)); }}};
    if (!a.quiet || !r.met())
        std::printf("%s\n", inverse::one_line(t, r).c_str());
    write_outputs(files, a.quiet);
    if (!r.met()) {
        std::fprintf(stderr, "pdwcam: inverse: no candidate meets every objective within its "
                             "tolerance; the nearest are written (exit 1)\n");
        return 1;
    }
    return 0;
}

} // namespace

Command add_inverse(CLI::App& app) {
    auto a = std::make_shared<InverseArgs>();
    CLI::App* sub = app.add_subcommand(
        "inverse", "From a target stiffness to a printable weave: search the fused/sliding "
                   "assignments of a cell (and optional parameters) for the design that meets "
                   "it (docs/inverse.md)");
    sub->add_option("target", a->target, "Target file (JSON, docs/inverse.md)")->required();
    sub->add_option("-o,--output", a->out,
                    "The best design as a design file (default <target>.best.json)");
    sub->add_option("--gcode", a->gcode, "Also compile the best design to this G-code file");
    sub->add_option("--json", a->json,
                    "The ranked candidates as JSON (with --shard: the shard's screened "
                    "candidates, for --merge)");
    sub->add_option("--csv", a->csv, "The ranked candidates as CSV");
    sub->add_option("--svg", a->svg, "Polar plot of the target against the top candidates' E");
    sub->add_option("--top", a->top, "Candidates in --json, --csv and --svg (default 10)")
        ->check(CLI::Range(1, 100000));
    sub->add_option("--shard", a->shard,
                    "Screen only shard i of N (i/N), e.g. $SLURM_ARRAY_TASK_ID/N; needs --json")
        ->type_name("i/N");
    sub->add_option("--merge", a->merge,
                    "Merge the --json files of every shard, then verify and write as one "
                    "unsharded run would")
        ->type_name("SHARD.json ...");
    sub->add_option("-j,--jobs", a->jobs,
                    "Threads for screening and verification (default: the machine's cores)")
        ->check(CLI::Range(0, 256));
    sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
    return {sub, [a] { return run_inverse(*a); }};
}

} // namespace pdw::app

// Compile-pipeline stages on n x n sliding grids (4 mm pitch, large-bed preset):
// strand graph (generation + CGAL crossings + connections), toolpath planning, G-code writing.
#include "design/design.hpp"
#include "design/strand_graph.hpp"
#include "gcode/compile.hpp"
#include "job/job.hpp"

#include <benchmark/benchmark.h>

using namespace pdw;

namespace {

design::Design grid_design(int n) {
    return design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/bench/designs/sliding-" +
                               std::to_string(n) + ".json");
}

void set_counters(benchmark::State& st, int n) {
    st.counters["crossings"] = static_cast<double>(n) * n;
    st.counters["crossings_per_s"] = benchmark::Counter(
        static_cast<double>(n) * n, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_StrandGraph(benchmark::State& st) {
    int n = static_cast<int>(st.range(0));
    design::Design d = grid_design(n);
    for (auto _ : st)
        benchmark::DoNotOptimize(job::strand_graph(d));
    set_counters(st, n);
}

void BM_PlanToolpath(benchmark::State& st) {
    int n = static_cast<int>(st.range(0));
    design::Design d = grid_design(n);
    design::StrandGraph g = job::strand_graph(d);
    for (auto _ : st)
        benchmark::DoNotOptimize(gcode::plan_toolpath(d, g, d.presets));
    set_counters(st, n);
}

void BM_WriteGcode(benchmark::State& st) {
    int n = static_cast<int>(st.range(0));
    design::Design d = grid_design(n);
    design::StrandGraph g = job::strand_graph(d);
    gcode::Toolpath tp = gcode::plan_toolpath(d, g, d.presets);
    for (auto _ : st)
        benchmark::DoNotOptimize(gcode::write_gcode(tp, d.presets, {}));
    set_counters(st, n);
}

void BM_CompileTotal(benchmark::State& st) {
    int n = static_cast<int>(st.range(0));
    design::Design d = grid_design(n);
    for (auto _ : st)
        benchmark::DoNotOptimize(job::compile(d));
    set_counters(st, n);
}

} // namespace

BENCHMARK(BM_StrandGraph)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanToolpath)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteGcode)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CompileTotal)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();

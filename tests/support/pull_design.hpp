#pragma once
// The fused diagonal pulls of #19's targets, as one design text for the tests and for
// `bench_sim pull N` (header-only, no test framework: the benchmark includes it too).

#include <cstdio>
#include <string>

namespace pdw::test {

/// The fused n x n grid at 4 mm pitch (4 mm overhangs) in 10 load steps: one corner held in a
/// 2 mm square, the opposite one moved by 3 (n - 1) / 19 mm in x and in y (the 20 x 20 pull's
/// 3 mm, at the same strain for every n).
inline std::string diagonal_pull_json(int n) {
    const double c = 2.0 * (n - 1), by = 3.0 * (n - 1) / 19.0;
    char buf[1024];
    std::snprintf(buf, sizeof buf, R"({"pdwcam": 1, "printer": "prusa-xl", "patterns": [{"type":
      "grid", "id": "g", "rows": %d, "columns": %d, "pitch_mm": 4, "overhang_mm": 4,
      "connections": {"default": "fused"}}], "simulation": {"steps": 10,
      "fix": [{"region": {"min_mm": [%g, %g], "max_mm": [%g, %g]}}],
      "displace": [{"region": {"min_mm": [%g, %g], "max_mm": [%g, %g]}, "by_mm": [%g, %g]}]}})",
                  n, n, -c - 1, -c - 1, -c + 1, -c + 1, c - 1, c - 1, c + 1, c + 1, by, by);
    return buf;
}

} // namespace pdw::test

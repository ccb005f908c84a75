#pragma once
// The simulator's one way of running work on threads: run(t) for t = 0 .. c - 1, each on its
// own thread (t = 0 on the caller's), joined before it returns; in_ranges on top of it.

#include <cstddef>
#include <thread>
#include <vector>

namespace pdw::sim {

template <class Run> void on_threads(std::size_t c, const Run& run) {
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < c; ++t)
        pool.emplace_back([&, t] { run(t); });
    run(0);
    for (auto& th : pool)
        th.join();
}

/// work(begin, end) on [0, n) in `parts` consecutive ranges, one per thread.
template <class Work> void in_ranges(std::size_t n, std::size_t parts, const Work& work) {
    on_threads(parts, [&](std::size_t t) { work(n * t / parts, n * (t + 1) / parts); });
}

} // namespace pdw::sim

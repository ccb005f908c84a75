#pragma once
// The simulator's one way of running work on threads: run(t) for t = 0 .. c - 1, each on its
// own thread (t = 0 on the caller's), joined before it returns.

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

} // namespace pdw::sim

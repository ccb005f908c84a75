#pragma once
// The linter's model of deposited material (internal to src/gcode/lint.cpp): extruded
// segments as beads, indexed by Z slab and XY cell, for "nozzle through deposit" (E016) and
// "travel over print" (W005).

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

namespace pdw::gcode::lint_detail {

constexpr double CONTACT_TOL = 0.02; // mm: a nozzle this close above a deposit touches it
constexpr double Z_WINDOW = 5.0;     // mm: deposits this far below the nozzle are dropped
constexpr double CELL = 2.0;         // mm: deposit hash cell

struct Deposit {
    float ax, ay, az, bx, by, bz, half_width;
    std::uint32_t line;
    std::uint32_t path; ///< continuous extrusion path it belongs to
    float path_s;       ///< path length at its end
};

/// The stretch of the current path behind the nozzle that is the strand being drawn, not
/// material "deposited earlier" (a curved descending ramp lies within a half width of itself).
constexpr double SELF_PATH_MM = 1.0;

/// Deposited segments, indexed by Z slab and XY cell. A nozzle at height z can only hit
/// deposits whose top is above z, so a query visits only the slabs from the move's lowest
/// point up: on a tall print, the current layer. Slabs far below the nozzle are dropped whole
/// (Z_WINDOW), so memory stays bounded on tall prints; weaves (a few mm tall) keep everything.
class DepositModel {
  public:
    void add(const Deposit& d) {
        int s0 = slab(std::min(d.az, d.bz)), s1 = slab(std::max(d.az, d.bz));
        s1 = std::min(s1, s0 + MAX_SLABS_PER_DEPOSIT); // a 20 mm tall extrusion is E002/E003
        for (int s = s0; s <= s1; ++s) {
            Slab& sl = slab_at(s);
            sl.deps.push_back(d); // indexed lazily, when a query first needs it
            sl.bounds.expand(
                {std::min(d.ax, d.bx) - d.half_width, std::min(d.ay, d.by) - d.half_width});
            sl.bounds.expand(
                {std::max(d.ax, d.bx) + d.half_width, std::max(d.ay, d.by) + d.half_width});
        }
    }

    /// Calls f(deposit) for deposits within `pad` of the XY segment a-b in slabs reaching above
    /// z_min (a deposit spanning several slabs may be seen once per slab) until f returns true.
    template <class F>
    void query(double ax, double ay, double bx, double by, double z_min, double pad, F&& f) {
        int first = slab(z_min);
        bool stop = false;
        for (auto it = m_slabs.lower_bound(first); it != m_slabs.end() && !stop; ++it) {
            Slab& sl = it->second; // (clang 14 cannot capture structured bindings)
            const Box2& b = sl.bounds;
            if (sl.deps.empty() || std::max(ax, bx) + pad < b.x_min ||
                std::min(ax, bx) - pad > b.x_max || std::max(ay, by) + pad < b.y_min ||
                std::min(ay, by) - pad > b.y_max)
                continue;
            for (; sl.indexed < sl.deps.size(); ++sl.indexed) {
                const Deposit& d = sl.deps[sl.indexed];
                if (std::hypot(d.bx - d.ax, d.by - d.ay) > MAX_INDEXED_MM)
                    continue; // far beyond any bed: reported as E002, not modelled
                std::uint32_t idx = static_cast<std::uint32_t>(sl.indexed);
                cells(d.ax, d.ay, d.bx, d.by, d.half_width,
                      [&](std::uint64_t k) { sl.insert(k, idx); });
            }
            ++sl.stamp;
            if (sl.seen.size() < sl.deps.size())
                sl.seen.resize(sl.deps.size(), 0);
            cells(ax, ay, bx, by, pad, [&](std::uint64_t k) {
                for (std::uint32_t e = sl.head(k); e != NONE && !stop; e = sl.next[e]) {
                    std::uint32_t i = sl.dep[e];
                    if (sl.seen[i] == sl.stamp)
                        continue;
                    sl.seen[i] = sl.stamp;
                    stop = f(sl.deps[i]);
                }
            });
        }
    }

    /// Drops the slabs whose top lies more than Z_WINDOW below z; returns deposits dropped.
    std::uint64_t prune_below(double z) {
        std::uint64_t dropped = 0;
        int limit = slab(z - Z_WINDOW);
        for (auto it = m_slabs.begin(); it != m_slabs.end();) {
            if (it->first < limit) {
                dropped += it->second.deps.size();
                it = m_slabs.erase(it);
            } else {
                ++it;
            }
        }
        return dropped;
    }

  private:
    static constexpr double SLAB = 0.5;              // mm
    static constexpr double MAX_INDEXED_MM = 1000.0; // longer deposits are not indexed
    static constexpr int MAX_SLABS_PER_DEPOSIT = 40;
    static constexpr std::uint32_t NONE = 0xffffffffu;
    static int slab(double z) {
        return static_cast<int>(std::floor(std::clamp(z, -1e6, 1e6) / SLAB));
    }

    /// One Z slab: its deposits and an open-addressing index from cell to a linked list of
    /// entries (flat arrays: no allocation per cell).
    struct Slab {
        std::vector<Deposit> deps;
        std::vector<std::uint64_t> keys;      // cell keys (EMPTY when free)
        std::vector<std::uint32_t> heads;     // first entry of each cell
        std::vector<std::uint32_t> dep, next; // entries
        std::vector<std::uint32_t> seen;
        std::uint32_t stamp = 0;
        std::size_t used = 0;
        std::size_t indexed = 0; // deposits [0, indexed) are in the cell index
        Box2 bounds = Box2::empty();
        static constexpr std::uint64_t EMPTY = ~0ull;

        int shift = 64; // 64 - log2(table size)
        std::size_t find(std::uint64_t k) const {
            std::size_t mask = keys.size() - 1;
            // Fibonacci hashing: the top bits of the product depend on every bit of the key.
            std::size_t h = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> shift);
            while (keys[h] != EMPTY && keys[h] != k)
                h = (h + 1) & mask;
            return h;
        }
        std::uint32_t head(std::uint64_t k) const {
            if (keys.empty())
                return NONE;
            std::size_t h = find(k);
            return keys[h] == k ? heads[h] : NONE;
        }
        void grow() {
            std::vector<std::uint64_t> ok = std::move(keys);
            std::vector<std::uint32_t> oh = std::move(heads);
            keys.assign(ok.empty() ? 1024 : ok.size() * 2, EMPTY);
            heads.assign(keys.size(), NONE);
            shift = 64 - std::countr_zero(keys.size());
            for (std::size_t i = 0; i < ok.size(); ++i)
                if (ok[i] != EMPTY) {
                    std::size_t h = find(ok[i]);
                    keys[h] = ok[i];
                    heads[h] = oh[i];
                }
        }
        void insert(std::uint64_t k, std::uint32_t idx) {
            if (2 * (used + 1) > keys.size())
                grow();
            std::size_t h = find(k);
            if (keys[h] == EMPTY) {
                keys[h] = k;
                heads[h] = NONE;
                ++used;
            }
            dep.push_back(idx);
            next.push_back(heads[h]);
            heads[h] = static_cast<std::uint32_t>(dep.size() - 1);
        }
    };

    Slab& slab_at(int s) { return m_slabs[s]; }

    /// Visits the cells a segment (widened by pad) may touch: its bounding box when that is
    /// small, else the neighbourhoods (3 x 3 cells, wider for a pad over a cell) of points
    /// every cell along it.
    template <class F> void cells(double ax, double ay, double bx, double by, double pad, F&& f) {
        auto key = [](long i, long j) {
            return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
                   static_cast<std::uint32_t>(j);
        };
        long i0 = static_cast<long>(std::floor((std::min(ax, bx) - pad) / CELL));
        long i1 = static_cast<long>(std::floor((std::max(ax, bx) + pad) / CELL));
        long j0 = static_cast<long>(std::floor((std::min(ay, by) - pad) / CELL));
        long j1 = static_cast<long>(std::floor((std::max(ay, by) + pad) / CELL));
        long n = (i1 - i0 + 1) * (j1 - j0 + 1);
        if (n <= 48) {
            for (long i = i0; i <= i1; ++i)
                for (long j = j0; j <= j1; ++j)
                    f(key(i, j));
            return;
        }
        double L = std::hypot(bx - ax, by - ay);
        if (!(L < MAX_INDEXED_MM))
            return;
        int steps = static_cast<int>(std::ceil(L / CELL)) + 1;
        const long k_pad = std::max(1L, static_cast<long>(std::ceil(std::min(pad, 100.0) / CELL)));
        long pi = LONG_MIN, pj = LONG_MIN;
        for (int k = 0; k <= steps; ++k) {
            double t = static_cast<double>(k) / steps;
            long ci = static_cast<long>(std::floor((ax + t * (bx - ax)) / CELL));
            long cj = static_cast<long>(std::floor((ay + t * (by - ay)) / CELL));
            if (ci == pi && cj == pj)
                continue;
            pi = ci;
            pj = cj;
            for (long di = -k_pad; di <= k_pad; ++di)
                for (long dj = -k_pad; dj <= k_pad; ++dj)
                    f(key(ci + di, cj + dj));
        }
    }

    std::map<int, Slab> m_slabs;
};

/// Closest approach of XY segments p(s) = a + s (b - a) and q(t) = c + t (d - c), s, t in [0, 1].
inline void closest(double ax, double ay, double bx, double by, double cx, double cy, double dx,
                    double dy, double& s, double& t, double& dist) {
    double ux = bx - ax, uy = by - ay, vx = dx - cx, vy = dy - cy, wx = ax - cx, wy = ay - cy;
    double a = ux * ux + uy * uy, b = ux * vx + uy * vy, c = vx * vx + vy * vy;
    double d = ux * wx + uy * wy, e = vx * wx + vy * wy;
    double den = a * c - b * b;
    s = 0;
    t = 0;
    if (a < 1e-18 && c < 1e-18) {
    } else if (a < 1e-18) {
        t = std::clamp(e / c, 0.0, 1.0);
    } else if (c < 1e-18) {
        s = std::clamp(-d / a, 0.0, 1.0);
    } else {
        s = den > 1e-18 ? std::clamp((b * e - c * d) / den, 0.0, 1.0) : 0.0;
        t = std::clamp((b * s + e) / c, 0.0, 1.0);
        s = std::clamp((b * t - d) / a, 0.0, 1.0);
    }
    double px = ax + s * ux - (cx + t * vx), py = ay + s * uy - (cy + t * vy);
    dist = std::hypot(px, py);
}

} // namespace pdw::gcode::lint_detail

#include "sim/bloch.hpp"

#include "sim/linear_solver.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <utility>

namespace pdw::sim {

namespace {
constexpr double TWO_PI = 6.283185307179586;
}

// One entry of a stencil's local Hessian (in the order local_hessians passes them), with the
// rows i, j of H(k) it adds to, the cell difference (j's cell minus i's) whose phase it takes,
// and its slots in the real form M = [[A, -B], [B, A]] (A = Re H symmetric, B = Im H
// antisymmetric; M's upper triangle: A in both diagonal blocks, -B_ij at (i, m + j) and
// B_ij = -B_ji at (j, m + i)).
struct BlochStability::Impl {
    std::vector<int> dofs;  ///< row -> full DoF
    std::vector<int> index; ///< full DoF -> row, or -1 (the macro strain)
    std::vector<char> seed;
    int m = 0;
    bool supported = true;
    struct Entry {
        int delta = 0; ///< into deltas
        int a_top = -1, a_bottom = -1, b_ij = -1, b_ji = -1;
    };
    std::vector<Entry> entries;
    std::vector<std::array<int, 2>> deltas;
    SparsePattern pattern;
    std::vector<double> scale; ///< per row of M (the DoF's lumped scale, twice)
    SparseSolver chol;
    std::vector<double> h; ///< local Hessian values of the current state, in entry order

    /// Calls `each(i, j, cell difference, value)` for every lower-triangle entry of every
    /// stencil's Hessian at net's state; false where unsupported.
    template <class Each> bool walk(const RodNetwork& net, Each&& each) const {
        return net.local_hessians(seed, [&](int n, const int* dof, const std::array<int, 2>* cell,
                                            const double* hl) {
            for (int a = 0, k = 0; a < n; ++a)
                for (int b = 0; b <= a; ++b, ++k) {
                    const int i = index[dof[a]], j = index[dof[b]];
                    if (i < 0 || j < 0)
                        continue;
                    each(i, j, std::array<int, 2>{cell[b][0] - cell[a][0], cell[b][1] - cell[a][1]},
                         hl[k]);
                }
        });
    }
    /// M's values for the wave 2 pi (t1, t2).
    void values(double t1, double t2, std::vector<double>& out) const {
        std::vector<double> c(deltas.size()), s(deltas.size());
        for (std::size_t d = 0; d < deltas.size(); ++d) {
            const double phi = TWO_PI * (t1 * deltas[d][0] + t2 * deltas[d][1]);
            c[d] = std::cos(phi);
            s[d] = std::sin(phi);
        }
        out.assign(pattern.row.size(), 0.0);
        for (std::size_t e = 0; e < entries.size(); ++e) {
            const Entry& en = entries[e];
            const double v = h[e];
            out[en.a_top] += v * c[en.delta];
            out[en.a_bottom] += v * c[en.delta];
            if (en.b_ij >= 0) {
                out[en.b_ij] -= v * s[en.delta];
                out[en.b_ji] += v * s[en.delta];
            }
        }
    }
};

BlochStability::BlochStability(const RodNetwork& net) : m(std::make_unique<Impl>()) {
    const std::size_t nd = net.dof_count();
    m->index.assign(nd, -1);
    m->seed.assign(nd, 0);
    for (std::size_t d = 0; d < nd; ++d)
        if (net.kind(d) != DofKind::Macro) {
            m->index[d] = static_cast<int>(m->dofs.size());
            m->dofs.push_back(static_cast<int>(d));
            m->seed[d] = 1;
        }
    const int n = static_cast<int>(m->dofs.size());
    m->m = n;
    // The entries and M's pattern (diagonal always present, for the neutral shift).
    struct Raw {
        int i, j, delta;
    };
    std::vector<Raw> raw;
    std::map<std::array<int, 2>, int> delta_of;
    std::set<std::pair<int, int>> cells; // (row, col), row <= col
    for (int i = 0; i < 2 * n; ++i)
        cells.insert({i, i});
    m->supported = m->walk(net, [&](int i, int j, std::array<int, 2> dl, double) {
        auto it = delta_of.find(dl);
        if (it == delta_of.end()) {
            it = delta_of.emplace(dl, static_cast<int>(m->deltas.size())).first;
            m->deltas.push_back(dl);
        }
        raw.push_back({i, j, it->second});
        const int lo = std::min(i, j), hi = std::max(i, j);
        cells.insert({lo, hi});
        cells.insert({n + lo, n + hi});
        if (i != j && (dl[0] != 0 || dl[1] != 0)) {
            cells.insert({i, n + j});
            cells.insert({j, n + i});
        }
    });
    if (!m->supported)
        return;
    SparsePattern& p = m->pattern;
    p.n = static_cast<std::size_t>(2 * n);
    p.col_start.assign(p.n + 1, 0);
    // Column-major with sorted rows: order the cells by (column, row).
    std::vector<std::pair<int, int>> byc;
    byc.reserve(cells.size());
    for (const auto& [r, c] : cells)
        byc.push_back({c, r});
    std::sort(byc.begin(), byc.end());
    p.row.resize(byc.size());
    for (std::size_t k = 0; k < byc.size(); ++k) {
        p.row[k] = byc[k].second;
        ++p.col_start[static_cast<std::size_t>(byc[k].first) + 1];
    }
    for (std::size_t c = 0; c < p.n; ++c)
        p.col_start[c + 1] += p.col_start[c];
    auto slot = [&](int r, int c) {
        const int* b = p.row.data() + p.col_start[c];
        const int* e = p.row.data() + p.col_start[c + 1];
        return static_cast<int>(std::lower_bound(b, e, r) - p.row.data());
    };
    m->entries.reserve(raw.size());
    for (const Raw& r : raw) {
        Impl::Entry en;
        en.delta = r.delta;
        const int lo = std::min(r.i, r.j), hi = std::max(r.i, r.j);
        en.a_top = slot(lo, hi);
        en.a_bottom = slot(n + lo, n + hi);
        const auto& dl = m->deltas[static_cast<std::size_t>(r.delta)];
        if (r.i != r.j && (dl[0] != 0 || dl[1] != 0)) {
            en.b_ij = slot(r.i, n + r.j);
            en.b_ji = slot(r.j, n + r.i);
        }
        m->entries.push_back(en);
    }
    m->scale.resize(p.n);
    for (int i = 0; i < n; ++i)
        m->scale[i] = m->scale[n + i] = net.dof_scale(static_cast<std::size_t>(m->dofs[i]));
    m->chol.analyze(p);
}

BlochStability::~BlochStability() = default;

bool BlochStability::supported() const {
    return m->supported;
}

BlochVerdict BlochStability::scan(const RodNetwork& net, int n, double neutral_eigenvalue) {
    BlochVerdict v;
    if (!m->supported || n < 2)
        return v;
    m->h.clear();
    m->h.reserve(m->entries.size());
    m->walk(net, [&](int, int, std::array<int, 2>, double value) { m->h.push_back(value); });
    // The waves of the N x N supercell but k = 0, one of each conjugate pair (m and -m mod N
    // have conjugate matrices, the same spectrum), by the supercell they repeat on.
    struct Wave {
        int cells, m1, m2;
    };
    std::vector<Wave> waves;
    for (int m1 = 0; m1 < n; ++m1)
        for (int m2 = 0; m2 < n; ++m2) {
            if (m1 == 0 && m2 == 0)
                continue;
            const int c1 = (n - m1) % n, c2 = (n - m2) % n;
            if (std::make_pair(c1, c2) < std::make_pair(m1, m2))
                continue; // its conjugate is tested
            const int g = std::gcd(std::gcd(m1, m2), n);
            waves.push_back({n / g, m1, m2});
        }
    std::stable_sort(waves.begin(), waves.end(),
                     [](const Wave& a, const Wave& b) { return a.cells < b.cells; });
    std::vector<double> values;
    for (const Wave& w : waves) {
        m->values(static_cast<double>(w.m1) / n, static_cast<double>(w.m2) / n, values);
        ++v.waves;
        Stability st = assess_stability(m->chol, m->pattern, values, m->scale, neutral_eigenvalue,
                                        StabilityDetail::Verdict);
        if (!st.stable) {
            v.stable = false;
            v.cells = w.cells;
            v.wave = {w.m1, w.m2};
            return v;
        }
    }
    return v;
}

void BlochStability::dense(const RodNetwork& net, double t1, double t2, std::vector<double>& re,
                           std::vector<double>& im, std::vector<double>& scale) const {
    const std::size_t n = static_cast<std::size_t>(m->m);
    re.assign(n * n, 0.0);
    im.assign(n * n, 0.0);
    m->walk(net, [&](int i, int j, std::array<int, 2> dl, double value) {
        const double phi = TWO_PI * (t1 * dl[0] + t2 * dl[1]);
        const std::size_t a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
        re[a * n + b] += value * std::cos(phi);
        im[a * n + b] += value * std::sin(phi);
        if (a != b) {
            re[b * n + a] += value * std::cos(phi);
            im[b * n + a] -= value * std::sin(phi);
        }
    });
    scale.assign(m->scale.begin(), m->scale.begin() + static_cast<std::ptrdiff_t>(n));
}

} // namespace pdw::sim

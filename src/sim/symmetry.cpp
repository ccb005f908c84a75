#include "sim/symmetry.hpp"

#include "core/geometry.hpp"
#include "core/text.hpp"
#include "sim/network.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace pdw::sim {

namespace {

constexpr double PI = std::numbers::pi;

double mod_pi(double a) {
    a = std::fmod(a, PI);
    return a < 0 ? a + PI : a;
}
/// Distance between two directions modulo pi.
double direction_gap(double a, double b) {
    const double d = mod_pi(a - b);
    return std::min(d, PI - d);
}

using Matrix = std::array<double, 4>; // row-major 2 x 2
Vec2 apply(const Matrix& r, Vec2 v) {
    return {r[0] * v.x + r[1] * v.y, r[2] * v.x + r[3] * v.y};
}

// The stencils hashed by the fractional lattice coordinates of their points' centroid.
class ShapeIndex {
  public:
    ShapeIndex(std::vector<RodNetwork::StencilShape> shapes, Vec2 a1, Vec2 a2, double tol)
        : m_shapes(std::move(shapes)), m_a1(a1), m_a2(a2), m_tol(tol) {
        for (std::size_t i = 0; i < m_shapes.size(); ++i)
            m_bins.emplace(key(bin(centroid(m_shapes[i]))), static_cast<int>(i));
    }
    const std::vector<RodNetwork::StencilShape>& shapes() const { return m_shapes; }
    static Vec2 centroid(const RodNetwork::StencilShape& s) {
        Vec2 c;
        for (int i = 0; i < s.n; ++i)
            c = c + s.p[static_cast<std::size_t>(i)];
        return s.n > 0 ? (1.0 / s.n) * c : c;
    }
    /// Whether the map x -> R x + t takes shape s onto one of the model's (up to a lattice
    /// translation).
    bool maps(const RodNetwork::StencilShape& s, const Matrix& r, Vec2 t) const {
        RodNetwork::StencilShape m = s;
        for (int i = 0; i < s.n; ++i)
            m.p[static_cast<std::size_t>(i)] = apply(r, s.p[static_cast<std::size_t>(i)]) + t;
        const Vec2 c = centroid(m);
        const auto [bu, bw] = bin(c);
        for (long du = -1; du <= 1; ++du)
            for (long dw = -1; dw <= 1; ++dw) {
                auto range = m_bins.equal_range(key({wrap(bu + du), wrap(bw + dw)}));
                for (auto it = range.first; it != range.second; ++it)
                    if (same(m, c, m_shapes[static_cast<std::size_t>(it->second)]))
                        return true;
            }
        return false;
    }

  private:
    static constexpr long BINS = 4096; // per lattice coordinate
    static long wrap(long b) { return ((b % BINS) + BINS) % BINS; }
    std::pair<long, long> bin(Vec2 c) const {
        const Vec2 u = lattice_coordinates(c, m_a1, m_a2);
        auto f = [](double x) {
            return wrap(static_cast<long>(std::floor((x - std::floor(x)) * BINS)));
        };
        return {f(u.x), f(u.y)};
    }
    static long long key(std::pair<long, long> b) { return b.first * BINS + b.second; }
    static bool close(double a, double b) {
        return std::abs(a - b) <= 1e-9 * std::max(1.0, std::max(std::abs(a), std::abs(b)));
    }
    // m (mapped, centroid c) against o: the same term and parameters, a lattice translation
    // between their centroids, and the same points with the same weights after it.
    bool same(const RodNetwork::StencilShape& m, Vec2 c, const RodNetwork::StencilShape& o) const {
        if (m.term != o.term || m.n != o.n || !close(m.stiff, o.stiff) || !close(m.gap, o.gap) ||
            !close(m.extra, o.extra))
            return false;
        const Vec2 u = lattice_coordinates(centroid(o) - c, m_a1, m_a2);
        const Vec2 lattice =
            std::round(u.x) * m_a1 + std::round(u.y) * m_a2; // the translation between them
        if (norm(centroid(o) - c - lattice) > m_tol)
            return false;
        std::array<bool, 4> used{};
        for (int i = 0; i < m.n; ++i) {
            const Vec2 p = m.p[static_cast<std::size_t>(i)] + lattice;
            bool found = false;
            for (int j = 0; j < o.n && !found; ++j) {
                const auto uj = static_cast<std::size_t>(j);
                if (used[uj] || norm(o.p[uj] - p) > m_tol)
                    continue;
                const auto& wm = m.weight[static_cast<std::size_t>(i)];
                if (!close(wm[0], o.weight[uj][0]) || !close(wm[1], o.weight[uj][1]))
                    continue;
                used[uj] = found = true;
            }
            if (!found)
                return false;
        }
        return true;
    }
    std::vector<RodNetwork::StencilShape> m_shapes;
    Vec2 m_a1, m_a2;
    double m_tol;
    std::unordered_multimap<long long, int> m_bins;
};

// The orthogonal maps of the plane that take the lattice (a1, a2) onto itself: mirrors about
// and turns onto its short vectors, kept where both a1 and a2 map onto lattice vectors.
std::vector<Matrix> lattice_maps(Vec2 a1, Vec2 a2) {
    std::vector<Matrix> cand;
    const double size = std::sqrt(std::abs(cross(a1, a2)));
    for (int i = -2; i <= 2; ++i)
        for (int j = -2; j <= 2; ++j) {
            const Vec2 v = static_cast<double>(i) * a1 + static_cast<double>(j) * a2;
            if (norm(v) < 1e-9 * size)
                continue;
            const double a = std::atan2(v.y, v.x);
            for (double axis : {a, a + PI / 2})
                cand.push_back({std::cos(2 * axis), std::sin(2 * axis), std::sin(2 * axis),
                                -std::cos(2 * axis)});
            if (std::abs(norm(v) - norm(a1)) < 1e-9 * size) {
                const double turn = a - std::atan2(a1.y, a1.x);
                cand.push_back({std::cos(turn), -std::sin(turn), std::sin(turn), std::cos(turn)});
            }
        }
    auto on_lattice = [&](Vec2 v) {
        const Vec2 u = lattice_coordinates(v, a1, a2);
        return std::abs(u.x - std::round(u.x)) < 1e-7 && std::abs(u.y - std::round(u.y)) < 1e-7;
    };
    std::vector<Matrix> out;
    for (const Matrix& r : cand) {
        if (!on_lattice(apply(r, a1)) || !on_lattice(apply(r, a2)))
            continue;
        bool dup = false;
        for (const Matrix& o : out) {
            double d = 0;
            for (int k = 0; k < 4; ++k)
                d = std::max(
                    d, std::abs(o[static_cast<std::size_t>(k)] - r[static_cast<std::size_t>(k)]));
            dup = dup || d < 1e-9;
        }
        if (!dup)
            out.push_back(r);
    }
    return out;
}

} // namespace

double DirectionSymmetry::apply(double theta) const {
    return mod_pi(mirror ? 2 * angle - theta : theta + angle);
}

std::string DirectionSymmetry::describe() const {
    return (mirror ? "mirror about " : "turn by ") + format_fixed(angle * 180 / PI, 1) + " deg";
}

std::vector<DirectionSymmetry> direction_symmetries(const RodNetwork& net) {
    const Vec2 a1 = net.cell().a1, a2 = net.cell().a2;
    const double size = std::sqrt(net.cell().area());
    const ShapeIndex index(net.stencil_shapes(), a1, a2, 1e-6 * size);
    const auto& shapes = index.shapes();
    std::vector<DirectionSymmetry> out;
    if (shapes.empty())
        return out;
    // The reference: a stencil of the rarest kind (term and parameters); a symmetry maps it
    // onto one of its own kind, which gives the candidate translations.
    auto kind_of = [&](const RodNetwork::StencilShape& s) {
        return std::array<double, 5>{static_cast<double>(s.term), s.stiff, s.gap, s.extra,
                                     static_cast<double>(s.n)};
    };
    std::vector<std::pair<std::array<double, 5>, int>> kinds;
    for (const auto& s : shapes) {
        auto k = kind_of(s);
        auto it = std::find_if(kinds.begin(), kinds.end(), [&](const auto& e) {
            for (std::size_t i = 0; i < 5; ++i)
                if (std::abs(e.first[i] - k[i]) > 1e-9 * std::max(1.0, std::abs(k[i])))
                    return false;
            return true;
        });
        if (it == kinds.end())
            kinds.push_back({k, 1});
        else
            ++it->second;
    }
    const auto rarest = std::min_element(kinds.begin(), kinds.end(), [](auto& a, auto& b) {
                            return a.second < b.second;
                        })->first;
    auto is_rarest = [&](const RodNetwork::StencilShape& s) {
        const auto k = kind_of(s);
        for (std::size_t i = 0; i < 5; ++i)
            if (std::abs(rarest[i] - k[i]) > 1e-9 * std::max(1.0, std::abs(k[i])))
                return false;
        return true;
    };
    const auto ref = std::find_if(shapes.begin(), shapes.end(), is_rarest);
    for (const Matrix& r : lattice_maps(a1, a2)) {
        const bool mirror = r[0] * r[3] - r[1] * r[2] < 0;
        DirectionSymmetry sym;
        sym.mirror = mirror;
        sym.angle = mod_pi(mirror ? 0.5 * std::atan2(r[2], r[0]) : std::atan2(r[2], r[0]));
        if (!mirror && std::min(sym.angle, PI - sym.angle) < 1e-9)
            continue; // the identity or the half turn: every direction onto itself
        // Mirrors about perpendicular axes act alike on directions (theta and theta + pi are
        // one direction): axes in [0, pi / 2).
        if (mirror) {
            sym.angle = std::fmod(sym.angle, PI / 2);
            if (sym.angle > PI / 2 - 1e-9)
                sym.angle = 0;
        }
        bool known = false;
        for (const auto& o : out)
            known = known || (o.mirror == sym.mirror && direction_gap(o.angle, sym.angle) < 1e-9);
        if (known)
            continue;
        const Vec2 rc = apply(r, ShapeIndex::centroid(*ref));
        bool found = false;
        for (std::size_t j = 0; j < shapes.size() && !found; ++j) {
            if (!is_rarest(shapes[j]))
                continue;
            const Vec2 t = ShapeIndex::centroid(shapes[j]) - rc;
            found = std::all_of(shapes.begin(), shapes.end(),
                                [&](const auto& s) { return index.maps(s, r, t); });
        }
        if (found)
            out.push_back(sym);
    }
    return out;
}

DirectionOrbits direction_orbits(const std::vector<double>& thetas,
                                 const std::vector<DirectionSymmetry>& sym) {
    const int n = static_cast<int>(thetas.size());
    // Union-find with the parity (mirror or not) of each direction's map to its parent.
    std::vector<int> parent(static_cast<std::size_t>(n));
    std::vector<char> parity(static_cast<std::size_t>(n), 0);
    for (int k = 0; k < n; ++k)
        parent[static_cast<std::size_t>(k)] = k;
    auto find = [&](int k) {
        char p = 0;
        while (parent[static_cast<std::size_t>(k)] != k) {
            p ^= parity[static_cast<std::size_t>(k)];
            k = parent[static_cast<std::size_t>(k)];
        }
        return std::pair<int, char>{k, p};
    };
    for (int k = 0; k < n; ++k)
        for (const auto& s : sym) {
            const double image = s.apply(thetas[static_cast<std::size_t>(k)]);
            for (int j = 0; j < n; ++j) {
                if (j == k || direction_gap(thetas[static_cast<std::size_t>(j)], image) > 1e-9)
                    continue;
                auto [rk, pk] = find(k);
                auto [rj, pj] = find(j);
                if (rk == rj)
                    continue;
                // The smaller index stays the root: the first direction of an orbit is solved.
                const char p = static_cast<char>(pk ^ pj ^ (s.mirror ? 1 : 0));
                if (rk < rj) {
                    parent[static_cast<std::size_t>(rj)] = rk;
                    parity[static_cast<std::size_t>(rj)] = p;
                } else {
                    parent[static_cast<std::size_t>(rk)] = rj;
                    parity[static_cast<std::size_t>(rk)] = p;
                }
            }
        }
    DirectionOrbits o;
    o.source.resize(static_cast<std::size_t>(n));
    o.mirrored.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        auto [r, p] = find(k);
        o.source[static_cast<std::size_t>(k)] = r;
        o.mirrored[static_cast<std::size_t>(k)] = p;
        o.solved += r == k;
    }
    return o;
}

} // namespace pdw::sim

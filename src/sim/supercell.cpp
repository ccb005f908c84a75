#include "sim/supercell.hpp"

#include "sim/homogenize_detail.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace pdw::sim {

namespace {

// A point's place in the unit lattice: its lattice coordinates relative to node 0, and their
// fractional parts quantised to 1e-3 of a lattice vector (the key).
constexpr long QUANTA = 1000;

struct LatticePlace {
    std::pair<long, long> key;
    double u = 0, v = 0;
};

LatticePlace place_of(Vec3 p, Vec3 origin, Vec2 a1, Vec2 a2) {
    const Vec2 uv = lattice_coordinates({p.x - origin.x, p.y - origin.y}, a1, a2);
    LatticePlace out;
    out.u = uv.x;
    out.v = uv.y;
    auto quantise = [](double w) {
        const long k = std::lround((w - std::floor(w)) * QUANTA);
        return k >= QUANTA ? 0 : k;
    };
    out.key = {quantise(out.u), quantise(out.v)};
    return out;
}

} // namespace

void map_to_supercell(const RodNetwork& unit, RodNetwork& super, Vec2 a1, Vec2 a2, double theta) {
    if (!unit.has_macro() || !super.has_macro())
        throw std::logic_error("map_to_supercell: both models need macro-strain DoFs");
    const auto& un = unit.nodes();
    const auto& sn = super.nodes();
    const Vec3 o_unit = un.at(0).rest, o_super = sn.at(0).rest;
    std::map<std::pair<long, long>, std::pair<int, LatticePlace>> by_key;
    for (std::size_t i = 0; i < un.size(); ++i) {
        LatticePlace pl = place_of(un[i].rest, o_unit, a1, a2);
        by_key[pl.key] = {static_cast<int>(i), pl};
    }
    const auto& qu = unit.state();
    const int m0u = unit.dof_macro(), m0s = super.dof_macro();
    auto H = detail::macro_matrix(theta, &qu[m0u], unit.options().macro);
    RodNetwork::Snapshot snap = super.snapshot();
    auto& qs = snap.q;
    std::vector<int> unit_of(sn.size(), -1);
    for (std::size_t i = 0; i < sn.size(); ++i) {
        LatticePlace pl = place_of(sn[i].rest, o_super, a1, a2);
        // The nearest counterpart within 1e-3 of a lattice vector (modulo whole cells), looked up
        // in the key's neighbours too: the strands of the supercell's patch are splines of their
        // own, whose points at the same arc length differ slightly from the unit cell's
        // (measured: up to 3.5e-5 of the lattice vector, 0.6 um, on a squares cell turned by
        // 20 deg), and round-off puts equal places either side of a quantum. Nodes are an edge
        // apart or more (1e-2 of a cell and up).
        const std::pair<int, LatticePlace>* match = nullptr;
        double best = 1.0 / QUANTA;
        for (long du = -1; du <= 1; ++du)
            for (long dv = -1; dv <= 1; ++dv) {
                auto it = by_key.find({(pl.key.first + du + QUANTA) % QUANTA,
                                       (pl.key.second + dv + QUANTA) % QUANTA});
                if (it == by_key.end())
                    continue;
                double eu = pl.u - it->second.second.u, ev = pl.v - it->second.second.v;
                eu -= std::round(eu);
                ev -= std::round(ev);
                const double off = std::max(std::abs(eu), std::abs(ev));
                if (off < best) {
                    best = off;
                    match = &it->second;
                }
            }
        if (!match)
            throw std::runtime_error("supercell node " + std::to_string(i) +
                                     " has no counterpart in the unit cell");
        const int k = match->first;
        unit_of[i] = k;
        const double di = std::round(pl.u - match->second.u);
        const double dj = std::round(pl.v - match->second.v);
        Vec2 t = di * a1 + dj * a2; // whole lattice translation, deformed by F = I + H
        double tx = t.x + H[0] * t.x + H[1] * t.y, ty = t.y + H[2] * t.x + H[3] * t.y;
        qs[3 * i] = o_super.x + (qu[3 * k] - o_unit.x) + tx;
        qs[3 * i + 1] = o_super.y + (qu[3 * k + 1] - o_unit.y) + ty;
        qs[3 * i + 2] = qu[3 * k + 2];
    }
    // Slides and joint frames by their node.
    std::map<int, int> unit_slide_of_node, unit_joint_of_node;
    for (std::size_t s = 0; s < unit.slides().size(); ++s)
        unit_slide_of_node[unit.slides()[s].node] = static_cast<int>(s);
    for (std::size_t j = 0; j < unit.joints().size(); ++j)
        unit_joint_of_node[unit.joints()[j].node] = static_cast<int>(j);
    for (std::size_t s = 0; s < super.slides().size(); ++s) {
        auto it = unit_slide_of_node.find(unit_of[super.slides()[s].node]);
        if (it == unit_slide_of_node.end())
            throw std::runtime_error("a sliding crossing of the supercell has none in the cell");
        qs[super.dof_slide(static_cast<int>(s))] = qu[unit.dof_slide(it->second)];
    }
    for (std::size_t j = 0; j < super.joints().size(); ++j) {
        auto it = unit_joint_of_node.find(unit_of[super.joints()[j].node]);
        if (it == unit_joint_of_node.end())
            throw std::runtime_error("a fused crossing of the supercell has none in the cell");
        snap.joints[j].rotation = unit.joints()[it->second].rotation;
        for (int c = 0; c < 3; ++c)
            qs[super.dof_joint(static_cast<int>(j)) + c] = qu[unit.dof_joint(it->second) + c];
    }
    // Twists: the mapped states are planar (no twist); anything else is not supported here.
    for (std::size_t e = 0; e < super.edge_count(); ++e)
        qs[super.dof_twist(static_cast<int>(e))] = 0;
    for (int c = 0; c < 3; ++c)
        qs[m0s + c] = qu[m0u + c];
    super.restore(snap);
    super.set_macro_direction(theta);
    super.update_frames(); // reference frames transported from rest to the mapped tangents
}

} // namespace pdw::sim

#pragma once
// Model construction helpers shared by the patch and periodic-cell builders.

#include "sim/network.hpp"

namespace pdw::sim {

/// A crossing (or strand end) on a rod: its node, lattice shift, arc length, joint, slide.
struct Anchor {
    int node = -1;
    Vec2 shift;
    double s = 0;
    int joint = -1;
    int slide = -1;
};

/// Adds a rod through the anchors (sorted by s), subdividing each link between consecutive
/// anchors. Closed: the last anchor is the first one's closure image.
void add_rod_from_anchors(RodNetwork& net, int strand, const std::vector<Anchor>& anchors,
                          bool closed, Vec2 closure_shift, double closure_s);

} // namespace pdw::sim

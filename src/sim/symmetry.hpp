#pragma once
// Point symmetries of a periodic cell's model and how they act on the directions of uniaxial
// load (internal to src/sim). A cell that a mirror or a turn maps onto itself answers a load
// along the mapped direction with the mapped state: the same E and nu, the macro shear negated
// by a mirror. A finite-strain sweep then solves one direction of each orbit.

#include <string>
#include <vector>

namespace pdw::sim {

class RodNetwork;

/// A symmetry x -> R x + t of a periodic model (up to a lattice translation) as it acts on load
/// directions: a mirror about the axis at `angle` maps theta to 2 angle - theta, a turn by
/// `angle` maps theta to theta + angle (directions modulo pi).
struct DirectionSymmetry {
    bool mirror = false;
    double angle = 0; ///< rad, in [0, pi)
    double apply(double theta) const;
    std::string describe() const; ///< "mirror about 45 deg", "turn by 90 deg"
};

/// The symmetries of the periodic model `net` in its current (rest) state, other than those
/// that leave every direction as it is (the identity, the half turn): the maps of its lattice
/// onto itself that take every stencil onto one of the same term and parameters (section
/// multiplier, sliding-limit gap and anchor distance) whose points (rod vertices, with the
/// weights of the sliding coordinates in their material coordinates) it maps onto, within 1e-6
/// of the cell's size. So sliders map onto sliders and fused crossings onto fused ones, and a
/// channel's asymmetric reach breaks the symmetry it breaks.
std::vector<DirectionSymmetry> direction_symmetries(const RodNetwork& net);

/// The orbits of the directions `thetas` (rad) under `sym`: for each direction the index of the
/// direction it is solved as (itself where it is solved) and whether the map between them is a
/// mirror. The first direction of each orbit is the one solved.
struct DirectionOrbits {
    std::vector<int> source;
    std::vector<char> mirrored;
    int solved = 0;
};
DirectionOrbits direction_orbits(const std::vector<double>& thetas,
                                 const std::vector<DirectionSymmetry>& sym);

} // namespace pdw::sim

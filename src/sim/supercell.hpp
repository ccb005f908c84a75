#pragma once
// A periodic state of the unit cell repeated over a supercell (tiles x tiles cells), to test
// the stability of the planar equilibrium against out-of-plane modes whose wavelength is longer
// than one cell.

#include "sim/network.hpp"

namespace pdw::sim {

/// Copies the planar state of `unit` (positions, slides, joint frames, macro strain in the
/// basis of theta) onto `super`, a periodic model of the same pattern and discretisation over
/// several cells: each supercell node takes its unit-cell counterpart's position, translated by
/// whole lattice vectors (a1, a2: the unit cell's) deformed by the macro strain. Throws
/// std::runtime_error when a node has no counterpart (a different discretisation).
void map_to_supercell(const RodNetwork& unit, RodNetwork& super, Vec2 a1, Vec2 a2, double theta);

} // namespace pdw::sim

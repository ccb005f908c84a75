#pragma once
// What the periodic pattern types say about their lattice, for homogenisation and the main
// job's check (src/sim). Each type's code lives in src/design/pattern_<type>.cpp.

#include "design/design.hpp"

#include <optional>
#include <string>

namespace pdw::design {

/// The lattice a periodic pattern repeats on, in the pattern's own frame.
struct Lattice {
    std::string kind;                      ///< "grid", "squares", "circles"
    double pitch_x_mm = 0, pitch_y_mm = 0; ///< one lattice unit
    int columns = 0, rows = 0;             ///< lattice units the pattern has
};

/// The pattern's lattice; nullopt with `why` for one that does not repeat with crossings (a
/// curve, squares that are not interleaved, a grid with strands in one direction only).
std::optional<Lattice> pattern_lattice(const Pattern& pattern, std::string* why);

/// Whether the pattern is one strand (a curve) that owns its crossings' connection rules
/// (its "connections" block, "tip", slider "self"), rather than a lattice of strands.
bool is_single_strand(const Pattern& pattern);

/// Resizes a periodic pattern so it covers `columns` x `rows` lattice units completely (a
/// grid's strands run a pitch past the last crossing), for periodic patches.
void resize_to_lattice(Pattern& pattern, int columns, int rows);

} // namespace pdw::design

#pragma once
// Plates: several parts on one bed, with object labels (M486) so a failed part can be cancelled.

#include "core/geometry.hpp"
#include "gcode/toolpath.hpp"
#include "presets/presets.hpp"

#include <string>
#include <vector>

namespace pdw::batch {

/// Where parts go: plates[i] lists (part index, centre of its footprint on the bed).
struct PlateLayout {
    struct Slot {
        std::size_t part;
        Vec2 centre;
    };
    std::vector<std::vector<Slot>> plates;
    std::vector<std::size_t> unplaceable; ///< parts larger than the bed
};

/// Shelf packing in part order: rows from the front-left, `spacing_mm` between footprints and
/// from the bed edges; a new plate when the next part does not fit. `sizes`: footprint
/// width x height in mm, strand width included.
PlateLayout pack_plates(const std::vector<Vec2>& sizes, const presets::Printer& printer,
                        double spacing_mm);

enum class PlateOrder {
    Sequential, ///< each part complete, one after another
    Together    ///< all parts' bottom strands, then all lifted strands, then all channels
};

struct PlatePart {
    std::string name;
    const gcode::Toolpath* toolpath; ///< planned at its plate position
};

/// One toolpath printing all parts, with travel re-planned above everything printed so far on
/// the plate, fans per role, and M486 object labels.
gcode::Toolpath stitch_plate(const std::vector<PlatePart>& parts, PlateOrder order,
                             const presets::Process& process);

} // namespace pdw::batch

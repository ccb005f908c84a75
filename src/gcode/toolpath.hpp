#pragma once
// Toolpath planning: the fabrication model of docs/fabrication.md. Strand graph + presets ->
// an ordered list of moves in bed coordinates (mm), ready for the G-code writer.

#include "core/geometry.hpp"
#include "design/strand_graph.hpp"
#include "presets/presets.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pdw::gcode {

/// Decimals of the coordinates the writer prints (0.001 mm); the planner checks what it must
/// on coordinates rounded so.
constexpr int XYZ_DECIMALS = 3;

enum class Role { BottomStrand, TopStrand, Channel, Travel };
/// pdwcam's name of a role ("Bottom strand", "Top strand", "Channel"), written as
/// "; pdwcam role: NAME" after each `;TYPE:` and used by `pdwcam lint` for its statistics.
const char* role_type_name(Role r);
/// The `;TYPE:` name of a role: PrusaSlicer's extrusion role it resembles, so slicer G-code
/// viewers colour and time it ("External perimeter", "Bridge infill", "Overhang perimeter").
const char* role_viewer_name(Role r);
/// The colour pdwcam draws a role in (SVG, the HTML report): "#2060c0" etc.
const char* role_colour(Role r);
/// The comment that names pdwcam's role of the moves after a `;TYPE:` line.
constexpr const char* ROLE_COMMENT = " pdwcam role: ";

struct Move {
    enum class Kind { Linear, Command };
    Kind kind = Kind::Linear;
    Vec3 to;                    ///< absolute target (Linear)
    double e = 0;               ///< relative filament length in mm (negative: retract)
    double feed_mm_per_min = 0; ///< Linear
    Role role = Role::Travel;
    std::uint32_t command = 0; ///< index into Toolpath::commands (Command)
};

/// Where each printed path begins in the move list (for comments and `show`).
struct PathStart {
    std::size_t move = 0;
    Role role = Role::BottomStrand;
    std::string label;   ///< "strand grid1.row3", "channel 17"
    std::size_t end = 0; ///< one past the path's last move (travel to the next path excluded)
};

struct ChannelGeometry {
    int crossing_id = 0;
    Vec3 start, apex, end; ///< nozzle positions, bed coordinates
    double first_half_mm = 0, second_half_mm = 0;
    double height_mm = 0; ///< clear height above the bottom strand's top at the apex
};

struct LiftGeometry {
    int crossing_id = 0;
    Vec2 at;                    ///< crossing position, bed coordinates
    double hold_half_mm = 0;    ///< half-length of the lifted plateau along the top strand
    double nozzle_z_mm = 0;     ///< nozzle height over the bottom strand
    double bottom_top_z_mm = 0; ///< top of the bottom strand
};

/// Where a slider comes down to the bed between two of its own sliding crossings: printed with a
/// bump there (which can catch on a bottom strand when it slides), simulated straight.
struct SliderDrop {
    std::string strand;                 ///< strand id
    int crossing_a = 0, crossing_b = 0; ///< the sliding crossings either side (ids)
    std::string reason; ///< what brings it down: "fused crossing 12 lies between", ...
};

/// Where the design lies on the bed: bed = target + R(rotation) (design - centre).
struct Placement {
    Vec2 centre;             ///< design coordinates: the centre of the strands' bounding box
    Vec2 target;             ///< bed coordinates it is placed at
    double rotation_rad = 0; ///< about the centre, counter-clockwise
    Vec2 to_bed(Vec2 design_point) const;
};

struct Toolpath {
    Placement placement;
    Vec3 start_position; ///< nozzle position after the start G-code
    std::vector<Move> moves;
    std::vector<std::string> commands; ///< raw G-code lines of Command moves, e.g. "M106 S255"
    std::vector<PathStart> paths;
    std::vector<ChannelGeometry> channels;
    std::vector<LiftGeometry> lifts;
    std::vector<SliderDrop> slider_drops;
    double filament_mm = 0; ///< total extruded filament (retractions excluded)
    double max_z_mm = 0;    ///< highest nozzle position while extruding
    int runs = 0;           ///< strand pieces printed in one go
    Box2 extrusion_bounds;  ///< of all extruding moves (nozzle centre), bed coordinates
};

/// Cross-section area of a strand (mm²): a stadium of width × height on the bed, a round strand
/// of diameter `width` in the air.
double strand_area_mm2(double width_mm, double height_mm, bool in_air);
/// Filament length per mm of path for a cross-section `area_mm2`.
double filament_per_mm(double area_mm2, double filament_diameter_mm);

/// How far the printed features of a crossing reach along its two strands from the crossing
/// (mm), per side (the crossing's strand[side]): a channel's feet plus half a bead along its
/// bottom strand (the long half where the toolpath puts it), the channel's or the weld's
/// footprint along the other strand.
struct FeatureReach {
    std::array<double, 2> back{}, fwd{}; ///< towards decreasing / increasing arc length
    /// At a sliding crossing whose slider comes down to the bed before the next crossing on it
    /// (a drop, Toolpath::slider_drops): how far the slider's material may move through the
    /// channel towards that drop (index 0: towards decreasing arc length on the slider, so the
    /// slide DoF decreases; 1: increasing) before its ramp's underside, below the bottom
    /// strand's top, reaches the bottom strand and catches. Unbounded where it stays lifted.
    std::array<double, 2> slide_room{1e300, 1e300};
};
/// The reach of every crossing of `graph` as plan_toolpath prints it (same channel shapes and
/// orientation, `pattern_sides` the patterns' own channel_long_side by pattern index); a
/// crossing that could not be printed (too shallow for a channel) gets the preset's half base.
/// For the simulator's sliding limits, so they come from the toolpath.
std::vector<FeatureReach>
feature_reach(const design::StrandGraph& graph, const presets::PresetSet& presets,
              const std::vector<std::optional<presets::ChannelSide>>& pattern_sides = {});

/// One line on the channels' sizes against the process's: clear height and first half, how
/// many kept the paper's (channel_height_mm, channel_half_base_mm) and how many had to grow
/// (for the clearance over the slider or the nozzle's body); empty without channels.
std::string channel_summary(const Toolpath& tp, const presets::Process& process);

/// Plans the whole print. Throws InputError (naming the design file, crossing ids and
/// positions in design coordinates) when crossings are too close, angles too shallow for a
/// channel or the design does not fit the printer's bed.
Toolpath plan_toolpath(const design::Design& design, const design::StrandGraph& graph,
                       const presets::PresetSet& presets);

} // namespace pdw::gcode

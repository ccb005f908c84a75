#pragma once
// The weave design as plain structs: what a design file says, after parsing and validation.
// Coordinates are design coordinates in mm (placement on the bed happens when compiling).

#include "core/geometry.hpp"
#include "presets/presets.hpp"

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace pdw::design {

constexpr int DESIGN_FORMAT_VERSION = 1;

enum class ConnectionType { Fused, Sliding };
enum class StrandRole { Structural, Actuation };

/// Which of the two strands at a sliding crossing slides (goes on top, through the channel).
struct SliderRule {
    enum class Kind {
        Horizontal, ///< the strand whose tangent is nearer the pattern's x axis
        Vertical,   ///< the strand whose tangent is nearer the pattern's y axis
        First,      ///< the strand generated first (lower strand index)
        Second,     ///< the strand generated second
        Self,       ///< the strand of the pattern that owns the rule (curves)
        Named       ///< a strand id or a pattern id
    };
    Kind kind = Kind::Vertical;
    std::string name; ///< for Named
};

/// One connection choice: fused, or sliding with an optional slider (else the block's slider).
struct ConnectionSpec {
    ConnectionType type = ConnectionType::Fused;
    std::optional<SliderRule> slider;
};

/// A periodic assignment over the pattern's lattice: `types[j][i]` for lattice cell (i, j)
/// modulo the size; each entry lists one spec (all crossings of the cell) or one per local
/// crossing index.
struct CellAssignment {
    int columns = 1, rows = 1;
    std::vector<std::vector<std::vector<ConnectionSpec>>> types; ///< [row][column][local]
    std::string json_path;
};

struct ConnectionRules {
    std::optional<ConnectionType> default_type;
    std::optional<SliderRule> slider;
    std::optional<CellAssignment> cell;
    std::optional<ConnectionType> tip; ///< curves: the crossing nearest the curve's end
    std::string json_path;
};

/// An override for one crossing, chosen by id or by position (nearest within tolerance).
struct CrossingOverride {
    std::optional<int> crossing_id;
    std::optional<Vec2> at_mm;
    double tolerance_mm = 1.0;
    ConnectionSpec spec;
    std::string json_path;
};

struct GridPattern {
    int columns = 0; ///< number of vertical strands (along y)
    int rows = 0;    ///< number of horizontal strands (along x)
    double pitch_x_mm = 0, pitch_y_mm = 0;
    double overhang_mm = 0; ///< how far strands run past the outermost crossings
};

struct SquaresPattern {
    int rows = 0, columns = 0; ///< of the primary lattice
    double side_mm = 0;
    double overlap = 0; ///< fraction of the side by which interleaved squares overlap corners
    bool interleaved = true;
};

struct CirclesPattern {
    int rows = 0, columns = 0;
    double radius_mm = 0;
    double overlap = 0; ///< fraction of the radius by which neighbouring circles overlap
};

struct CurvePattern {
    std::vector<Vec2> points;
    bool spline = true; ///< C² interpolating spline through the points, else a polyline
    bool closed = false;
    StrandRole role = StrandRole::Structural;
};

struct Pattern {
    std::string id;
    std::string json_path;
    /// One alternative per pattern type; each has its own file, src/design/pattern_<type>.cpp.
    using Shape = std::variant<GridPattern, SquaresPattern, CirclesPattern, CurvePattern>;
    Shape shape;
    Vec2 offset_mm;
    double rotation_deg = 0;
    ConnectionRules connections;
    /// The long (extended) half of the channels this pattern's strands carry: the pattern's
    /// own choice, else the process's channel_long_side.
    std::optional<presets::ChannelSide> channel_long_side;
};

struct Placement {
    std::optional<Vec2> center_mm; ///< bed position of the design's bounding-box centre
    double rotation_deg = 0;
};

/// Boundary conditions and loads for `pdwcam simulate` (design coordinates, mm and N).
/// A region selects every model node whose rest position lies in its box; `at_mm` selects the
/// node nearest to a point.
struct NodeSelector {
    std::optional<Box2> region;
    std::optional<Vec2> at_mm;
    std::vector<std::string> strands; ///< only nodes on these strands or patterns (ids)
    std::string json_path;
};
struct FixSpec {
    NodeSelector where;
    bool rotations = true; ///< also fix twists of edges inside and fused-joint rotations there
};
struct DisplacementSpec {
    NodeSelector where;
    Vec3 by_mm;
};
struct ForceSpec {
    NodeSelector where;
    Vec3 force_n; ///< total, shared equally by the selected nodes
};
/// A force along a strand at one of its ends (actuation): positive pulls the end outward along
/// the strand, negative pushes it in (compression).
struct AxialForceSpec {
    std::string strand;
    bool at_start = true;
    double force_n = 0;
    /// Held in a guide (the way a strand is pushed through a tube): the end and its neighbour
    /// move only along the strand's end direction (x or y).
    bool guided = true;
    std::string json_path;
};
enum class SimModel { Auto, Planar, Full3D };
struct SimulationSpec {
    std::vector<FixSpec> fix;
    std::vector<DisplacementSpec> displace;
    std::vector<ForceSpec> forces;
    std::vector<AxialForceSpec> axial_forces;
    int steps = 10;
    SimModel model = SimModel::Auto;
    double max_edge_mm = 0; ///< 0: chosen from the geometry (see sim::auto_edge_length)
    std::string json_path = "/simulation";
};

struct Design {
    std::string file; ///< path as given, for messages
    std::string name;
    std::vector<Pattern> patterns;
    ConnectionRules connections;
    std::vector<CrossingOverride> overrides;
    Placement placement;
    /// The printer, material and process, resolved when the design is read (an embedded
    /// preset's name, a preset file relative to the design, or an object with "inherits" and
    /// overrides; the embedded defaults where the design names none) and checked against the
    /// printer's and material's limits.
    presets::PresetSet presets;
    std::string design_dir; ///< directory of the design file, for relative preset paths
    std::optional<SimulationSpec> simulation;
};

/// Presets chosen on the command line (`--printer`, `--material`, `--process`: an embedded
/// name, a .json file or a PrusaSlicer .ini, relative to the working directory); each given
/// one replaces the design's own.
struct PresetChoice {
    std::string printer, material, process;
};

/// Parses and validates a design file. Throws InputError (file, JSON pointer, what is wrong).
Design load_design(const std::string& path, const PresetChoice& choice = {});
/// Parses design JSON text; `file` names it in messages.
Design parse_design(const std::string& json_text, const std::string& file,
                    const PresetChoice& choice = {});

const char* to_string(ConnectionType t);

} // namespace pdw::design

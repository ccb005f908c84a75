#pragma once
// Strands (sampled curves with roles) and the crossings between them, each fused or sliding.

#include "core/geometry.hpp"
#include "design/design.hpp"

#include <string>
#include <vector>

namespace pdw::design {

struct Strand {
    std::string id;   ///< "<pattern>.<name>", e.g. "grid1.row3"; a curve's own id
    int pattern = -1; ///< index into Design::patterns
    StrandRole role = StrandRole::Structural;
    bool closed = false;
    std::vector<Vec2> points; ///< polyline vertices (closed: last joins first, not repeated)
    std::vector<double> s;    ///< arc length at each vertex (s[0] = 0)
    double length = 0;        ///< total arc length (closed: includes the closing segment)
    /// Rest-shape description for the simulator: the control points the user gave and whether
    /// they are interpolated by a C² spline (else the polyline itself).
    std::vector<Vec2> control_points;
    bool spline = false;
    /// Lattice address inside its pattern: grid row (family 0, j) / column (family 1, i);
    /// squares primary (0) / interleaved (1) at (i, j); circles (i, j). -1 for curves.
    int family = -1;
    int lat_i = 0, lat_j = 0;

    std::size_t segment_count() const { return closed ? points.size() : points.size() - 1; }
    Vec2 point_at(double arc) const;   ///< position at arc length (wrapped if closed)
    Vec2 tangent_at(double arc) const; ///< unit tangent at arc length
    /// Arc lengths of the polyline vertices where the strand turns by more than min_turn_deg
    /// (interior vertices of open strands; none for splines, which are smooth).
    std::vector<double> sharp_corners(double min_turn_deg) const;
};

/// A lattice address of a crossing for periodic assignments: cell (i, j), local index.
struct LatticeIndex {
    int i = 0, j = 0, local = 0;
    bool valid = false;
};

struct Crossing {
    int id = 0;               ///< 1-based, ordered by position (y, then x)
    int strand[2] = {-1, -1}; ///< strand indices, strand[0] < strand[1] (or equal: self-crossing)
    double s[2] = {0, 0};     ///< arc length of the crossing on each strand
    Vec2 pos;
    double angle_deg = 90; ///< angle between the strands, in (0, 90]
    ConnectionType type = ConnectionType::Fused;
    int slider = -1;  ///< 0 or 1: which of strand[] slides (is on top); -1 when fused
    int pattern = -1; ///< pattern of both strands, or -1 when they differ
    LatticeIndex lattice;
    std::string rule; ///< what decided the type, for `show`

    int sliding_strand() const { return slider < 0 ? -1 : strand[slider]; }
    int bottom_strand() const { return slider < 0 ? -1 : strand[1 - slider]; }
};

struct StrandGraph {
    std::vector<Strand> strands;
    std::vector<Crossing> crossings;
    /// Crossing indices along each strand, sorted by arc length: (crossing index, which side).
    std::vector<std::vector<std::pair<int, int>>> along;
    Box2 bounds() const; ///< bounding box of all strand points
};

struct GraphOptions {
    /// Crossings nearer than this with three or more strands are "more than two strands in one
    /// point". Typically the strand width.
    double merge_distance_mm = 0.5;
    /// Crossing angles below this are treated as tangential contact.
    double min_angle_deg = 5.0;
};

/// Generates strands, finds crossings (CGAL exact predicates), assigns connections.
/// Throws InputError naming the design file and positions on unsupported geometry.
StrandGraph build_strand_graph(const Design& design, const GraphOptions& options = {});

/// Sampled strands of all patterns, in design coordinates (no crossings yet).
std::vector<Strand> generate_strands(const Design& design);

/// Finds every crossing between and within strands. Fills strand/s/pos/angle only.
std::vector<Crossing> find_crossings(const std::vector<Strand>& strands, const std::string& file,
                                     const GraphOptions& options);

/// Decides fused/sliding and the slider of every crossing from the design's rules.
void assign_connections(const Design& design, StrandGraph& graph);

/// Draws strands and numbered crossings (type, sliding direction) as SVG text.
std::string render_graph_svg(const StrandGraph& graph, const std::string& title);

/// The strands and the numbered crossings as JSON (`show --json`, kind "crossings"): per
/// crossing its id, position, angle, both strands, type, slider and the rule that decided it,
/// and "flip_override": the entry of the design's "overrides" that turns it fused <-> sliding.
std::string graph_json(const StrandGraph& graph, const std::string& design_name);

} // namespace pdw::design

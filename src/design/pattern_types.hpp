#pragma once
// One home per pattern type (internal to src/design). Each type's JSON parsing, scale check,
// strand generation, lattice, lattice index of a crossing and periodic resizing live in its
// own file, src/design/pattern_<type>.cpp, as overloads on the type's struct; the callers
// dispatch with std::visit over Pattern::shape (pattern_common.cpp), so a new alternative in
// design.hpp without its overloads fails to compile. A new pattern type: its struct in the
// variant, one file here, its part of docs/design.schema.json.

#include "core/json_reader.hpp"
#include "design/patterns.hpp"
#include "design/strand_graph.hpp"

#include <string>
#include <type_traits>
#include <vector>

namespace pdw::design::detail {

constexpr double CURVE_SEGMENT_MM = 0.25; ///< sampling of splines and circles

/// A pattern's placement: pattern coordinates -> design coordinates.
struct Frame {
    Vec2 offset;
    double rot_rad = 0;
    Vec2 to_design(Vec2 local) const { return offset + rotated(local, rot_rad); }
};
Frame frame_of(const Pattern& p);
/// Design coordinates -> the pattern's frame (a point, or a direction).
Vec2 to_local(const Pattern& p, Vec2 design_point);
Vec2 dir_to_local(const Pattern& p, Vec2 design_direction);

/// A strand of pattern `pattern` through `pts` (pattern coordinates), placed by `f`.
Strand make_strand(std::string id, int pattern, std::vector<Vec2> pts, bool closed, const Frame& f);

/// The limits every pattern is checked against before anything is generated, so an absurd
/// design fails in milliseconds instead of after seconds of generation.
struct ScaleCheck {
    const Design& design;
    double width_mm; ///< the strand width: features smaller than it print on top of each other
    static constexpr double MAX_CROSSINGS = 1e6;  ///< a 1000 x 1000 grid; a bed holds ~500 x 500
    static constexpr double MAX_EXTENT_MM = 2000; ///< no printer bed is 2 m across
    [[noreturn]] void fail(const Pattern& p, const std::string& key, const std::string& what) const;
    /// The pattern would span `size` mm along the value at `key`.
    void extent(const Pattern& p, const std::string& key, double size) const;
    /// rows x columns shapes of `per_shape` crossings each, past what any bed holds.
    void too_many(const Pattern& p, const char* what, int rows, int columns, int per_shape) const;
    static std::string mm(double v);
};

/// The crossing of strands `a` and `b` (both of pattern `p`) and its lattice address.
struct CrossingOf {
    const Pattern& p;
    const Strand& a;
    const Strand& b;
    const Crossing& c;
    double s_on(const Strand& st) const { return &st == &a ? c.s[0] : c.s[1]; }
};

// ---- grid (pattern_grid.cpp) ----
const char* type_name(std::type_identity<GridPattern>);
bool single_strand(const GridPattern&);
GridPattern parse_shape(JsonObject& o, std::type_identity<GridPattern>);
void check_scale(const Pattern& p, const GridPattern& g, const ScaleCheck& check);
void generate(const GridPattern& g, int pattern, const std::string& id, const Frame& f,
              std::vector<Strand>& out);
LatticeIndex lattice_index(const GridPattern& g, const CrossingOf& x);
std::optional<Lattice> lattice(const GridPattern& g, std::string* why);
void resize(GridPattern& g, int columns, int rows);

// ---- squares (pattern_squares.cpp) ----
const char* type_name(std::type_identity<SquaresPattern>);
bool single_strand(const SquaresPattern&);
SquaresPattern parse_shape(JsonObject& o, std::type_identity<SquaresPattern>);
void check_scale(const Pattern& p, const SquaresPattern& q, const ScaleCheck& check);
void generate(const SquaresPattern& q, int pattern, const std::string& id, const Frame& f,
              std::vector<Strand>& out);
LatticeIndex lattice_index(const SquaresPattern& q, const CrossingOf& x);
std::optional<Lattice> lattice(const SquaresPattern& q, std::string* why);
void resize(SquaresPattern& q, int columns, int rows);

// ---- circles (pattern_circles.cpp) ----
const char* type_name(std::type_identity<CirclesPattern>);
bool single_strand(const CirclesPattern&);
CirclesPattern parse_shape(JsonObject& o, std::type_identity<CirclesPattern>);
void check_scale(const Pattern& p, const CirclesPattern& c, const ScaleCheck& check);
void generate(const CirclesPattern& c, int pattern, const std::string& id, const Frame& f,
              std::vector<Strand>& out);
LatticeIndex lattice_index(const CirclesPattern& c, const CrossingOf& x);
std::optional<Lattice> lattice(const CirclesPattern& c, std::string* why);
void resize(CirclesPattern& c, int columns, int rows);

// ---- curve (pattern_curve.cpp) ----
const char* type_name(std::type_identity<CurvePattern>);
bool single_strand(const CurvePattern&);
CurvePattern parse_shape(JsonObject& o, std::type_identity<CurvePattern>);
void check_scale(const Pattern& p, const CurvePattern& c, const ScaleCheck& check);
void generate(const CurvePattern& c, int pattern, const std::string& id, const Frame& f,
              std::vector<Strand>& out);
LatticeIndex lattice_index(const CurvePattern& c, const CrossingOf& x);
std::optional<Lattice> lattice(const CurvePattern& c, std::string* why);
void resize(CurvePattern& c, int columns, int rows);

// ---- dispatch (pattern_common.cpp) ----
/// The "type" names in variant order, for the design reader's one_of.
std::vector<std::string> pattern_type_names();
/// Parses the shape of the type named `type` (one of pattern_type_names()).
Pattern::Shape parse_pattern_shape(JsonObject& o, const std::string& type);
/// Every pattern's scale, before generation.
void check_pattern_scale(const Design& design, double width_mm);
/// The lattice address of a crossing between two strands of one pattern.
LatticeIndex pattern_lattice_index(const Design& d, const StrandGraph& g, const Crossing& c);

} // namespace pdw::design::detail

#pragma once
// `pdwcam inverse`: from a target stiffness to a printable weave. A target names a base design
// (one periodic pattern and its presets), the cell whose crossings may change (fused, or
// sliding with either strand on top), optional parameters to vary (sweep-style JSON pointers),
// and objectives on the homogenised stiffness. The search screens assignments with the
// small-strain tangent, one per symmetry class (lattice translations and the point symmetries
// that map the pattern and the allowed states onto themselves), then verifies the best with the
// fabrication planner (they must compile) and, where asked, at finite strain.

#include "batch/sweep.hpp"
#include "design/design.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pdw::inverse {

// ---------------------------------------------------------------- the target (target.cpp)

/// One objective term. Each gives a residual r >= 0, r <= 1 meaning "within tolerance".
struct Term {
    enum class Kind { Modulus, Poisson, Anisotropy, Mechanism, FiniteModulus };
    Kind kind = Kind::Modulus;
    double theta_deg = 0;
    double strain = 0; ///< FiniteModulus: the applied strain
    std::optional<double> value, min, max;
    /// Modulus, Anisotropy, FiniteModulus: relative (0.1 = 10 %, on a log scale); Poisson:
    /// absolute.
    double tolerance = 0.1;
    double weight = 1;
    bool mechanism = true; ///< Mechanism: whether theta must be (true) or must not be one
    std::string json_path;
    std::string label() const; ///< e.g. "E(0)", "nu(45)", "E(90) at 10 %"
};

enum class Secondary { Channels, PrintTime };

struct Target {
    std::string file, name;
    std::string base_json, base_file; ///< the base design (JSON text) and where it came from
    std::vector<batch::Parameter> parameters;
    int columns = 1, rows = 1;      ///< the searched cell, in lattice units
    std::vector<std::string> codes; ///< allowed per crossing: F, H, V, S1, S2
    std::vector<Term> terms;
    Secondary secondary = Secondary::Channels;
    std::string method = "auto"; ///< auto, exhaustive, evolutionary
    long evaluations = 5000;     ///< homogenisations at most (auto: exhaustive when it fits)
    std::uint64_t seed = 1;
    int verify = 10;       ///< candidates compiled (and verified at finite strain) in rank order
    std::string text_hash; ///< of the target file, so shard files cannot be mixed up
    bool has_finite() const;
};

/// Reads a target file. Throws InputError naming the file and JSON pointer.
Target load_target(const std::string& path);
Target parse_target(const std::string& text, const std::string& file);

// ------------------------------------------------------- the search space (space.cpp)

/// Per crossing of the cell: fused, or sliding with Crossing::strand[0] / strand[1] on top.
enum State : std::uint8_t { Fused = 0, Slide0 = 1, Slide1 = 2 };
using Assignment = std::vector<std::uint8_t>; ///< one State per site

/// A crossing of the searched cell (lattice unit (i, j), local index) in the pattern's frame.
struct Site {
    int i = 0, j = 0, local = 0;
    Vec2 pos;            ///< a representative position (pattern frame, mm)
    Vec2 tangent[2];     ///< of strand[0] and strand[1] at the crossing (pattern frame)
    std::string code[2]; ///< the design code that makes strand[k] slide: "H"/"V" or "S1"/"S2"
};

/// A symmetry of the pattern and the allowed states: site k goes to to[k], and a slider on
/// strand[s] becomes one on strand[s ^ swap[k]] there. `point` (0..7) names its linear part:
/// rotations by 0, 90, 180, 270 degrees, then mirrors about the axes at 0, 45, 90, 135 degrees
/// of the pattern frame.
struct Symmetry {
    std::vector<int> to, from; ///< from: the inverse permutation

    std::vector<std::uint8_t> swap;
    int point = 0;
};

struct Space {
    std::string kind; ///< grid, squares, circles
    int columns = 1, rows = 1, locals = 1;
    double pattern_rotation_deg = 0;
    std::vector<Site> sites;                        ///< ordered by (j, i, local)
    std::vector<std::vector<std::uint8_t>> allowed; ///< allowed states per site, ascending
    std::vector<Symmetry> group;                    ///< identity first
    /// The image of x under group element g.
    Assignment apply(const Symmetry& g, const Assignment& x) const;
    /// The least image of x over the group (its class's representative).
    Assignment canonical(const Assignment& x) const;
    bool is_canonical(const Assignment& x) const;
    /// All assignments of the allowed states (product of the allowed set sizes).
    double assignments() const;
    /// The class representatives in lexicographic order (exhaustive search).
    std::vector<Assignment> classes() const;
    /// The number of distinct assignments in x's class.
    std::size_t class_size(const Assignment& x) const;
    /// The direction (deg, design frame) of x's profile that is seen along theta_deg in its
    /// image under a group element of linear part `point`.
    double source_theta(int point, double theta_deg) const;
    /// The design's connections cell for x: rows top first, one code per local crossing.
    std::vector<std::vector<std::vector<std::string>>> cell_codes(const Assignment& x) const;
    /// x as text, one character per site (F, or the slider's code's first letter / digit).
    std::string text(const Assignment& x) const;
};

/// The searched cell of the design's single periodic pattern (its connections are ignored):
/// the sites from a generated patch, the allowed states from `codes`, the symmetry group.
/// Throws InputError (`file`, `where`) when the pattern is not periodic or a code does not fit.
Space build_space(const design::Design& base, int columns, int rows,
                  const std::vector<std::string>& codes, const std::string& file,
                  const std::string& where);

/// `base` with its pattern's connections set to x's cell (overrides and other rules removed).
design::Design with_assignment(const design::Design& base, const Space& space, const Assignment& x);

// --------------------------------------------------------------- the search (search.cpp)

/// The small-strain tangent of a candidate's cell.
struct Profile {
    bool ok = false;
    std::string reason;
    std::array<double, 9> tangent{};
    double area_mm2 = 0;
    double e_min = 0, e_max = 0; ///< over 1-degree directions (orientation-independent)
};
Profile homogenise(const design::Design& d);

struct FiniteValue {
    double e_n_per_mm = 0;
    bool converged = false;
    std::string model, reason;
};

struct Candidate {
    std::size_t param = 0;           ///< parameter combination index
    std::vector<std::string> labels; ///< one value label per parameter
    std::size_t order = 0;           ///< exhaustive: class index; evolutionary: discovery order
    Assignment member;               ///< the orientation of its class that meets the target best
    std::size_t class_size = 1;
    Profile profile;
    int point = 0;                 ///< the symmetry's linear part from representative to member
    std::vector<double> residuals; ///< per Target::terms (NaN: a finite term not yet verified)
    double distance = 0;           ///< sqrt(sum w r^2 / sum w) over the evaluated terms
    bool met = false;              ///< every term within tolerance
    double sliding_fraction = 0;
    // Verification (the planner and, where asked, finite strain):
    bool verified = false;
    std::string refused; ///< why the planner refused the specimen (then never proposed)
    double print_time_s = 0, filament_g = 0;
    int channels = 0;                ///< sliding crossings of the specimen
    std::vector<FiniteValue> finite; ///< per finite term, in order
};

struct Summary {
    std::string method;
    double assignments = 0;      ///< in the whole space, per parameter combination, summed
    std::size_t classes = 0;     ///< symmetry classes (exhaustive: all; else: evaluated)
    std::size_t evaluations = 0; ///< homogenisations
    std::size_t failed = 0;      ///< candidates whose homogenisation failed
    std::size_t refused = 0;     ///< compiled and refused by the planner
    std::size_t group_order = 0; ///< symmetries of the first parameter combination's space
    double screen_seconds = 0, verify_seconds = 0;
    int threads = 1;
    std::string shard; ///< "i/N" of a shard run
};

struct Result {
    Summary summary;
    std::vector<Candidate> ranked;    ///< screened candidates, best first (verified ones on top)
    std::vector<Space> spaces;        ///< per parameter combination
    std::vector<std::string> designs; ///< per parameter combination: the base with its values
    std::vector<std::size_t> pareto;  ///< indices into ranked: distance vs the secondary objective
    bool met() const { return !ranked.empty() && ranked.front().met; }
};

struct Options {
    int threads = 0; ///< 0: the machine's cores
    int shard_index = 0, shard_count = 1;
    bool sharded = false; ///< a shard run (its result says which shard, for merging)
    std::function<void(const std::string&)> say; ///< progress lines (stderr)
};

/// The spaces and base designs of every parameter combination, nothing screened.
Result prepare(const Target& target);
/// The value labels of parameter combination `param` (the first parameter varies slowest).
std::vector<std::string> combination_labels(const Target& target, std::size_t param);
/// Sorts best first: candidates that meet the target by the secondary objective (then
/// distance), the others by distance; ties by parameter combination and class order.
void rank(const Target& target, std::vector<Candidate>& candidates);

/// Screens (this shard of) the space: every class or an evolutionary search, ranked.
Result screen(const Target& target, const Options& options);
/// Ranks the union of shard results (their JSON texts) exactly as one unsharded screen would.
Result merge_shards(const Target& target, const std::vector<std::string>& shard_json,
                    const std::vector<std::string>& shard_files);
/// Compiles the best in rank order until `target.verify` compile (refused ones are dropped from
/// the ranking), evaluates finite-strain terms on them, re-ranks and computes the front.
void verify(const Target& target, Result& result, const Options& options);

/// The terms' residuals and distance of one orientation of a profile (screening).
void evaluate(const Target& target, const Space& space, Candidate& c);
void finish_distance(const Target& target, Candidate& c);
/// What candidate c achieves for term k (E or nu at its direction in c's orientation, the
/// anisotropy, E / E max for a mechanism term, the finite-strain E once verified; NaN if not).
double achieved(const Target& target, const Space& space, const Candidate& c, std::size_t k);

// --------------------------------------------------------------- outputs (output.cpp)

/// The specimen design of candidate `c` (a normal design file, pretty JSON).
std::string design_json(const Target& target, const Result& r, const Candidate& c);
std::string ranked_json(const Target& target, const Result& r, std::size_t top);
std::string ranked_csv(const Target& target, const Result& r, std::size_t top);
/// Polar plot of target against achieved E(theta) for the top candidates.
std::string polar_svg(const Target& target, const Result& r, std::size_t top);
std::string one_line(const Target& target, const Result& r);

} // namespace pdw::inverse

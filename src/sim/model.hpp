#pragma once
// The rod-network model: discrete elastic rods sharing one node per crossing, Eulerian sliding
// coordinates where a strand slides, rigid joint frames where strands are fused, and optional
// macro-strain DoFs with periodic images for homogenisation. Plain data; no Eigen in here.

#include "core/geometry.hpp"
#include "design/strand_graph.hpp"

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pdw::sim {

/// Strand cross-section and material, from the printed strand (an ellipse w x h).
struct Section {
    double youngs_modulus_mpa = 3500;
    double poisson = 0.4;
    double width_mm = 0.5;
    double height_mm = 0.5;
    double area() const;           ///< mm²
    double i_in_plane() const;     ///< mm⁴, bending in the sheet's plane
    double i_out_of_plane() const; ///< mm⁴
    double torsion_j() const;      ///< mm⁴ (ellipse)
    double ea() const { return youngs_modulus_mpa * area(); } ///< N
};

/// How far the printed features of a crossing reach along each of its two strands, from the
/// crossing (mm), per side (the crossing's strand[side]): a channel's feet along the strand that
/// carries it, the channel's or the weld's width along the other.
struct CrossingReach {
    std::array<double, 2> back{}, fwd{}; ///< towards decreasing / increasing arc length
    /// How far a sliding crossing's slide may go each way (decreasing, increasing) before a
    /// bump its slider is printed with catches (gcode::FeatureReach::slide_room).
    std::array<double, 2> slide_room{1e300, 1e300};
};

struct ModelOptions {
    /// Whether the bumps a slider is printed with where it comes down between its crossings
    /// (CrossingReach::slide_room) stop its channels: a hard limit once its ramp reaches the
    /// bottom strand. Off by default: on, squares Type 2 is no longer soft along its sliders
    /// at 10 %, against the paper's measurement (docs/simulation.md).
    bool bump_limits = false;
    double max_edge_mm = 1.0;    ///< discretisation: longest rod edge
    int min_edges_per_link = 2;  ///< edges between consecutive crossings (or a crossing and an end)
    double fillet_mm = 0;        ///< rest-shape corner rounding of polyline strands (0: the
                                 ///< strand width, as printed)
    double sliding_gap_mm = 0.5; ///< closest a channel comes to a fixed crossing / strand end
    /// The printed features' reach on a strand graph (job::model_options derives it from the
    /// toolpath, so the limits are where the printed channel meets what is fixed on its
    /// slider: limit_gap). Empty: every sliding limit keeps sliding_gap_mm.
    std::function<std::vector<CrossingReach>(const design::StrandGraph&)> feature_reach;
    /// Every sliding limit keeps sliding_gap_mm even where feature_reach is given (what-ifs).
    bool uniform_sliding_gap = false;
    /// The stiffness bias of the channels' material: the carrier's bending and twisting
    /// stiffness (EI, GJ) is multiplied by this over each channel's base, between its feet
    /// (from feature_reach). The arch's bead bends with the strand it is fused to; along the
    /// strand it adds next to nothing (an arch straightens), so EA stays. 1: no bias.
    double channel_section = 1;
    double sliding_regularizer_n_per_mm = 1e-4; ///< friction-like spring on each sliding coordinate
    /// Scale on the fused-joint coupling energy (1: each edge at a joint bends against the joint
    /// frame over its half edge, a clamp). A diagnostic for comparing with other formulations
    /// (docs/simulation.md: the authors' joint); not a design or CLI value.
    double joint_coupling = 1;
    /// Periodic cells at finite strain: which macro displacement gradients G the cell may take
    /// for a strain h0 along d (n across it; h1, h2 free). They are the same material at small
    /// strain and differ where the cell can turn against the load (docs/simulation.md):
    /// - UniaxialStress (the default): G = h0 d d^T + h1 n n^T + h2 (d n^T + n d^T), symmetric:
    ///   no shear stress and no turning moment on the cell.
    /// - LongStrip: G = h0 d d^T + h1 n n^T + h2 d n^T, i.e. G d = h0 d: the load axis stays on
    ///   its line, as between the grips of a long strip.
    /// - Authors: G = h0 d d^T + h1 n n^T + h2 n d^T, i.e. d^T G = h0 d^T: every periodic pair's
    ///   projection on d prescribed, as the authors' code does; lines across the load cannot
    ///   turn.
    enum class MacroKinematics { UniaxialStress, LongStrip, Authors };
    MacroKinematics macro = MacroKinematics::UniaxialStress;
    /// How the strand graph of a generated patch (homogenisation cells, supercells) is built:
    /// the crossing merge distance is the strand width, as for the G-code.
    design::GraphOptions graph;
    int threads = 0; ///< assembly threads (0: up to 4, as the machine has cores)
    /// Tests: derivatives by jets seeded on every DoF (the reference) instead of closed forms
    /// in the stencils' inputs (RodNetwork::use_reference_derivatives).
    bool reference_derivatives = false;
    /// Held regions (design coordinates) and the strands they hold (empty: all): where such a
    /// strand leaves one, the patch gets a node on the boundary and one a thousandth of an edge
    /// inside, so the held edge ends exactly at the boundary and the clamp acts there
    /// (second-order exact, wherever the boundary falls).
    struct HoldRegion {
        Box2 box;
        std::vector<int> strands;
    };
    std::vector<HoldRegion> hold_regions;
};

/// Polyline corners sharper than this cannot pass through a channel (a sliding limit).
constexpr double SHARP_CORNER_DEG = 30;

/// What a sliding limit keeps a channel from passing on its slider.
enum class LimitFeature { Crossing, StrandEnd, Corner };
/// The gap a sliding limit keeps (material distance along the slider, mm) between the channel
/// of sliding crossing `slide` and a feature fixed on its slider (`fixed`, `fixed_side`: the
/// crossing and the slider's side there, for LimitFeature::Crossing), lying towards increasing
/// arc length when `forward`: the channel's reach plus the feature's (a weld's, or a carried
/// channel's feet; half the strand width for a corner; nothing for the strand's end), or
/// `options.sliding_gap_mm` without `reach`.
double limit_gap(const ModelOptions& options, const std::vector<CrossingReach>* reach,
                 const design::StrandGraph& graph, double strand_width_mm, int slide, bool forward,
                 LimitFeature feature, int fixed = -1, int fixed_side = 0);

/// What each DoF is (for masks, units and reports).
enum class DofKind { X, Y, Z, Twist, JointX, JointY, JointZ, Slide, Macro };

/// A rod vertex: a node (possibly a periodic image, shifted by a lattice vector) at material
/// coordinate m = s + (1 - lambda) * slide_a + lambda * slide_b on the strand's rest curve.
struct RodVertex {
    int node = -1;
    Vec2 shift;
    double s = 0;
    int slide_a = -1, slide_b = -1;
    double lambda = 0;
};

struct Rod {
    int strand = -1;          ///< design strand (rest curve) index
    std::vector<RodVertex> v; ///< closed: the last vertex is the first one's closure image
    bool closed = false;
    Vec2 closure_shift;
    double closure_s = 0;
    int first_edge = 0;            ///< index of its first edge in the model's edge list
    std::vector<int> fused_vertex; ///< per vertex: joint index, or -1
};

struct Node {
    Vec3 rest;
    int crossing = -1; ///< graph crossing index, or -1 for rod-interior / end nodes
    int joint = -1;
    int strand = -1; ///< for non-crossing nodes: the strand it lies on
    double s = 0;    ///< and its arc length there
    bool strand_end = false;
};

struct Joint {
    int node = -1;
    int crossing = -1;
    std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1}; ///< accumulated frame, row-major
};

struct Slide {
    int crossing = -1;
    int node = -1;
    int rod = -1;
    double s = 0; ///< rest arc length on the sliding strand
};

/// Periodic cell description for homogenisation (lattice vectors in mm).
struct PeriodicCell {
    Vec2 a1, a2;
    double area() const { return std::abs(cross(a1, a2)); }
};

class RodNetwork;

/// Builds the model of a finite patch: every strand one rod, every crossing one node.
std::unique_ptr<RodNetwork> build_patch_model(const design::StrandGraph& graph,
                                              const Section& section,
                                              const ModelOptions& options = {});

/// "uniaxial-stress", "long-strip", "authors" (the CLI's and the JSON's names).
const char* to_string(ModelOptions::MacroKinematics k);
/// The kinematics of a name above; false when there is none.
bool parse_macro_kinematics(const std::string& name, ModelOptions::MacroKinematics& k);

/// Energy term selection (for tests and reports).
enum class Term { Stretch, Bend, Joint, SlideLimit, Regularizer, External, COUNT };
const char* to_string(Term t);
constexpr int TERM_COUNT = static_cast<int>(Term::COUNT);

} // namespace pdw::sim

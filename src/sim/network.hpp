#pragma once
// The assembled rod network: DoF layout, energy, gradient and sparse Hessian over the free DoFs.

#include "sim/model.hpp"
#include "sim/objective.hpp"

#include <array>
#include <vector>

namespace pdw::sim {

template <int N> struct Jet;

class RestCurve;

class RodNetwork final : public Objective {
  public:
    RodNetwork(const design::StrandGraph& graph, const Section& section,
               const ModelOptions& options);
    ~RodNetwork() override;

    // ---- construction (used by the builders) ----
    int add_node(const Node& n);
    int add_joint(int node, int crossing);
    int add_slide(const Slide& s);
    /// Adds a rod; joints at fused vertices couple the adjacent edges. Returns its index.
    int add_rod(Rod rod);
    void enable_macro(const PeriodicCell& cell); ///< adds 3 macro-strain DoFs
    /// Finishes construction: DoF layout, stencils, rest state. All DoFs start free.
    void finalize();

    // ---- layout ----
    std::size_t dof_count() const { return m_q.size(); }
    DofKind kind(std::size_t dof) const { return m_kind[dof]; }
    /// The full DoF index of free position i (get()'s order).
    std::size_t free_dof(std::size_t i) const { return static_cast<std::size_t>(m_free_index[i]); }
    int dof_x(int node) const { return 3 * node; }
    int dof_twist(int edge) const { return m_twist0 + edge; }
    int dof_joint(int joint) const { return m_joint0 + 3 * joint; }
    int dof_slide(int slide) const { return m_slide0 + slide; }
    int dof_macro() const { return m_macro0; }
    bool has_macro() const { return m_macro0 >= 0; }

    const std::vector<Node>& nodes() const { return m_nodes; }
    const std::vector<Rod>& rods() const { return m_rods; }
    const std::vector<Joint>& joints() const { return m_joints; }
    const std::vector<Slide>& slides() const { return m_slides; }
    const design::StrandGraph& graph() const { return m_graph; }
    const Section& section() const { return m_section; }
    const ModelOptions& options() const { return m_options; }
    const PeriodicCell& cell() const { return m_cell; }
    std::size_t edge_count() const { return m_edges.size(); }

    /// Full state: positions (mm), twists and joint increments (rad), slides (mm), macro strain.
    std::vector<double>& state() { return m_q; }
    const std::vector<double>& state() const { return m_q; }
    /// Free-DoF mask over the full state; changing it rebuilds the sparsity pattern.
    void set_free(const std::vector<char>& free);
    const std::vector<char>& free_mask() const { return m_free; }
    /// External dead loads on the full DoFs (N on positions); energy -f.q.
    std::vector<double>& loads() { return m_load; }
    /// Macro-strain basis direction (radians): H = h0 d d^T + h1 n n^T + h2 (d n^T + n d^T).
    void set_macro_direction(double theta_rad);

    /// Position of a rod vertex in the current (or given) state.
    Vec3 vertex_position(const RodVertex& v) const;
    Vec3 vertex_position(const RodVertex& v, const std::vector<double>& q) const;
    /// Rest position of a rod vertex (its rest curve at its current material coordinate).
    Vec3 vertex_rest_position(const Rod& rod, const RodVertex& v) const;

    /// Rest curve of a strand at arc length s (z = 0).
    Vec3 rest_point(int strand, double s) const;
    /// Refines where the rest curves of two strands cross, from a starting guess (s0, s1).
    void refine_crossing(int strand0, int strand1, double& s0, double& s1) const;

    /// Energy of the full state q by term (N mm).
    std::array<double, TERM_COUNT> energy_by_term(const std::vector<double>& q) const;
    double energy_full(const std::vector<double>& q, unsigned term_mask = ~0u) const;
    /// Elastic energy per edge of the current state (N mm), indexed by Rod::first_edge + k:
    /// the edge's stretching and joint arms, half of the bending and twisting at each of its
    /// vertices. Sums to the stretch, bend and joint terms; sliding limits are not per edge.
    std::vector<double> edge_energies() const;
    /// The gradient over the free DoFs at the current state moved by `dq` (over all DoFs, zero
    /// on the free ones: the held DoFs' motion along a load path) minus the gradient at the
    /// current state, summed over only the stencils that read a moving DoF (the others'
    /// gradient does not change); loads are not included. A load step's tangent at the cost
    /// of the clamps' stencils instead of an assembly.
    std::vector<double> gradient_change(const std::vector<double>& dq);
    /// Gradient over all DoFs (for reactions and tests).
    std::vector<double> gradient_full(const std::vector<double>& q, unsigned term_mask = ~0u);
    /// Energy derivative with respect to one DoF (free or not), evaluating only the stencils
    /// that involve it.
    double partial_derivative(int dof) const;
    /// Dense Hessian over all DoFs (tests only: small models).
    std::vector<double> hessian_full_dense(const std::vector<double>& q, unsigned term_mask = ~0u);
    /// Bloch waves of a periodic state (sim/bloch.hpp): each stencil's Hessian at the current
    /// state over the DoFs `seed` marks (a mask over the full DoFs; out-of-plane ones are
    /// always seeded as in 3D), each DoF with the lattice cell the stencil reads it from (whole
    /// lattice vectors of cell(), relative to the stencil's own rod). `h` is the lower triangle
    /// in the order of `dof`, as for derivatives(). False, with nothing passed, where a stencil
    /// reads one DoF from two cells (a cell too small for its stencils: use a supercell).
    /// What one stencil reads, for symmetry tests (sim/symmetry.hpp): its term and parameters,
    /// and the points it reads at the current state: rod vertices (their positions with the
    /// weights of the sliding coordinates in their material coordinates, sorted) or, for a
    /// regulariser, its slide's node. A sliding limit: its anchor vertices and the material
    /// distance between its anchors (`extra`).
    struct StencilShape {
        Term term = Term::Stretch;
        double stiff = 1, gap = 0, extra = 0;
        int n = 0;
        std::array<Vec2, 4> p{};
        std::array<std::array<double, 2>, 4> weight{};
    };
    std::vector<StencilShape> stencil_shapes() const;
    using LocalHessianSink =
        std::function<void(int n, const int* dof, const std::array<int, 2>* cell, const double* h)>;
    bool local_hessians(const std::vector<char>& seed, const LocalHessianSink& sink) const;
    /// Planar kernels: when the free DoFs and the state are planar (no z, twist or out-of-plane
    /// joint rotation), stencils are evaluated by 2D formulas that equal the 3D ones restricted
    /// to the plane (tested), at a fraction of the cost. On by default.
    void allow_planar_kernels(bool allow) { m_allow_planar = allow; }
    /// Derivatives by jets seeded on every DoF of a stencil (the reference, tests only) instead
    /// of closed forms in the stencil's inputs (Vars), which the DoFs map to linearly.
    void use_reference_derivatives(bool on) { m_reference_derivatives = on; }
    /// Benchmarks: derivatives() assembles only the terms in `mask` (bit per Term).
    void restrict_assembly(unsigned mask) { m_assembly_mask = mask; }
    /// Benchmarks: derivatives()'s memory traffic without its arithmetic, on the same threads
    /// and buffers: every stencil adds 1 at its free DoFs' gradient entries and at its Hessian
    /// slots (so hess[k] counts the stencil entries summed into slot k; grad less the load, as in
    /// derivatives()). Its time is the floor of an assembly into this storage.
    void assembly_traffic(std::vector<double>& grad, std::vector<double>& hess);
    /// Assembly threads (ModelOptions::threads: 0 up to 4, as the machine has cores).
    void set_assembly_threads(int threads) { m_options.threads = threads; }
    /// Refreshes reference frames (parallel transport to the current tangents) and folds the
    /// joint increments into the joint frames.
    void update_frames();

    /// The whole mutable state (DoFs, reference frames, joint frames), to retry a load step.
    struct Snapshot {
        std::vector<double> q;
        std::vector<std::array<double, 3>> ref_t, ref_d1;
        std::vector<Joint> joints;
    };
    Snapshot snapshot() const { return {m_q, m_ref_t, m_ref_d1, m_joints}; }
    void restore(const Snapshot& s) {
        m_q = s.q;
        m_ref_t = s.ref_t;
        m_ref_d1 = s.ref_d1;
        m_joints = s.joints;
    }

    // ---- Objective over the free DoFs ----
    std::size_t size() const override { return m_free_index.size(); }
    void get(std::vector<double>& x) const override;
    void set(const std::vector<double>& x) override;
    double value() const override;
    double value_at(const std::vector<double>& x) override;
    void derivatives(std::vector<double>& grad, std::vector<double>& hess_values) override;
    const SparsePattern& pattern() const override;
    void accept() override { update_frames(); }
    void scale(std::vector<double>& d) const override;
    /// The lumped stiffness scale() gives a DoF (free or not).
    double dof_scale(std::size_t dof) const;
    double residual(const std::vector<double>& grad) const override;
    void perturb(double amplitude, unsigned seed) override;
    double roundoff_residual() const override { return m_roundoff; }

  private:
    /// Edge e's reference frame transported to its current tangent (update_frames).
    void transport_frame(std::size_t e);
    struct Stencil;
    template <class T> struct Vars;
    struct EdgeRef {
        int rod, k;
    };
    /// A stencil's inputs from the DoF values get(d) (double, or jets seeded on the DoFs).
    template <class T, class Get> Vars<T> gather_vars(const Stencil& st, Get&& get) const;
    /// A stencil's energy: its kernel's times the stencil's section multiplier.
    template <class T> T stencil_energy(const Stencil& st, const Vars<T>& x) const;
    template <class T> T unit_stencil_energy(const Stencil& st, const Vars<T>& x) const;
    template <class T>
    void rest_state(const Stencil& st, const Vars<T>& x, T& len, T& k1, T& k2, T& tw) const;
    void rest_state_jets(const Stencil& st, const Vars<double>& x, Jet<4>* r) const;
    template <class T> T planar_energy(const Stencil& st, const Vars<T>& x) const;
    /// Adds the macro-strain displacement of a periodic image shifted by `shift` to (x, y):
    /// the one place the macro DoFs (strain in the loading direction's frame) map to positions.
    template <class T, class Get> void macro_shift(Vec2 shift, Get&& get, T& x, T& y) const;
    /// Whether a rod vertex is a periodic image whose position carries the macro strain.
    bool macro_image(const RodVertex& v) const {
        return m_macro0 >= 0 && (v.shift.x != 0 || v.shift.y != 0);
    }
    /// Evaluates a stencil's rest quantities once (nothing slides in it) and marks it cached.
    void cache_rest_state(Stencil& st) const;
    bool planar_state(const std::vector<double>& q) const;
    static int seed_dofs(const Stencil& st, const std::vector<int>* to_free,
                         std::array<int, 20>& local, std::array<int, 20>& seeded);
    template <class Sink>
    void stencil_derivatives(const Stencil& st, const std::vector<double>& q,
                             const std::vector<int>* to_free, Sink&& sink) const;
    template <int N, class Sink>
    void stencil_derivatives_n(const Stencil& st, const std::vector<double>& q,
                               const std::array<int, 20>& local, int nseed,
                               const std::array<int, 20>& seeded, Sink& sink) const;
    struct InputRow;
    struct Input;
    template <class T> static T& input_of(Vars<T>& x, const Input& in);
    static int seed_of(const Stencil& st, const std::array<int, 20>& local, int dof);
    void add_dof_row(InputRow& row, const Stencil& st, const std::array<int, 20>& local, int dof,
                     double coef) const;
    void add_position_rows(InputRow* rows, int comps, const Stencil& st,
                           const std::array<int, 20>& local, int i, double sign) const;
    void add_material_row(InputRow& row, const Stencil& st, const std::array<int, 20>& local,
                          int i) const;
    template <class Sink>
    static void project_inputs(const InputRow* rows, int nin, const double* g_in,
                               const double* h_in, int nseed, const std::array<int, 20>& seeded,
                               Sink& sink);
    template <class Sink>
    void stretch_derivatives(const Stencil& st, const Vars<double>& x0,
                             const std::array<int, 20>& local, int comps, int nseed,
                             const std::array<int, 20>& seeded, Sink& sink) const;
    template <class Sink>
    bool closed_form_derivatives(const Stencil& st, const Vars<double>& x0,
                                 const std::array<int, 20>& local, int nseed,
                                 const std::array<int, 20>& seeded, Sink& sink) const;
    template <class Sink>
    void reduced_derivatives(const Stencil& st, const std::vector<double>& q,
                             const std::array<int, 20>& local, int nseed,
                             const std::array<int, 20>& seeded, Sink& sink) const;
    template <int N, class Sink>
    void reduced_derivatives_n(const Stencil& st, const Vars<double>& x0, const Input* in, int nin,
                               int nseed, const std::array<int, 20>& seeded, Sink& sink) const;
    void gather(Stencil& st) const;
    /// The lattice cell each of a stencil's DoFs is read from (local_hessians); false where one
    /// DoF is read from two cells.
    bool dof_cells(const Stencil& st, std::array<std::array<int, 2>, 20>& cell) const;
    /// Per edge of `rod`: the section multiplier (ModelOptions::channel_section over the bases
    /// of the channels its strand carries, 1 elsewhere).
    std::vector<double> channel_stiffness(const Rod& rod,
                                          const std::vector<CrossingReach>& reach) const;
    void build_pattern() const;
    /// derivatives() and assembly_traffic(): per_stencil(st, sink) over the stencils, summed
    /// into grad (less the load) and the CSC values hess.
    template <class PerStencil>
    void assemble(std::vector<double>& grad, std::vector<double>& hess,
                  const PerStencil& per_stencil);
    void update_roundoff();
    /// ModelOptions::threads, or up to 4 as the machine has cores (assembly and energies).
    int assembly_threads() const;
    double evaluate(const std::vector<double>& q, unsigned mask,
                    std::array<double, TERM_COUNT>* by_term) const;

    const design::StrandGraph& m_graph;
    Section m_section;
    ModelOptions m_options;
    std::vector<RestCurve> m_curves;
    std::vector<Node> m_nodes;
    std::vector<Rod> m_rods;
    std::vector<EdgeRef> m_edges;
    std::vector<Joint> m_joints;
    std::vector<Slide> m_slides;
    std::vector<Stencil> m_stencils;
    PeriodicCell m_cell;
    bool m_macro_enabled = false;
    double m_macro_theta = 0;

    int m_twist0 = 0, m_joint0 = 0, m_slide0 = 0, m_macro0 = -1;
    std::vector<DofKind> m_kind;
    std::vector<double> m_q, m_load;
    std::vector<char> m_free;
    std::vector<int> m_free_index; ///< free position -> full DoF
    std::vector<int> m_full_to_free;
    std::vector<std::array<double, 3>> m_ref_t, m_ref_d1; ///< per edge reference frame
    // Built on first use after the free set changes.
    mutable SparsePattern m_pattern;
    /// Per stencil: the CSC slot of each of its free DoFs' pairs (lower triangle, in the
    /// stencil's order), in one array: stencil s's from slots[slot_start[s]].
    struct Slots {
        std::vector<int> slots;
        std::vector<std::size_t> slot_start;
        const int* of(std::size_t s) const { return slots.data() + slot_start[s]; }
    };
    mutable Slots m_slots;
    mutable bool m_pattern_dirty = true;
    /// The free set before the last change, with its pattern and slots when they were built:
    /// switching back (planar <-> 3D at each out-of-plane check) costs no rebuild.
    struct Layout {
        std::vector<char> free;
        std::vector<int> free_index, full_to_free;
        SparsePattern pattern;
        Slots slots;
        bool built = false;
    };
    Layout m_previous;
    bool m_allow_planar = true;
    bool m_reference_derivatives = false;
    unsigned m_assembly_mask = ~0u;
    double m_roundoff = 0; ///< force round-off at the rest state's size and shortest edge
    mutable bool m_planar_now = false; ///< set per evaluation by planar_state()
    std::vector<std::vector<double>> m_thread_grad, m_thread_hess; ///< assembly threads' sums
};

} // namespace pdw::sim

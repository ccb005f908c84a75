// The rod network's energy kernels (stretch, bend-twist in 3D and planar, fused joints, sliding
// limits, regulariser, loads), their forward-mode derivatives per stencil, and the assembly of
// the gradient and sparse Hessian over the free DoFs.
#include "sim/closed_form.hpp"
#include "sim/energies.hpp"
#include "sim/network.hpp"
#include "sim/network_stencil.hpp"
#include "sim/parallel.hpp"
#include "sim/rest_curve.hpp"
#include "sim/rod_math.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <new>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <utility>

namespace pdw::sim {

using namespace network_detail;

template <class T, class Get>
RodNetwork::Vars<T> RodNetwork::gather_vars(const Stencil& st, Get&& get) const {
    Vars<T> x;
    if (st.rod >= 0) {
        const Rod& rod = m_rods[st.rod];
        for (int i = 0; i < st.nv; ++i) {
            const RodVertex& v = rod.v[st.vtx[i]];
            const int d = 3 * v.node;
            x.p[i] = {get(d) + v.shift.x, get(d + 1) + v.shift.y, get(d + 2)};
            macro_shift(v.shift, get, x.p[i].x, x.p[i].y);
            x.m[i] = material<T>(v, get, m_slide0);
        }
        for (int i = 0; i < 2; ++i)
            x.twist[i] = st.edge[i] >= 0 ? T(get(m_twist0 + st.edge[i])) : T(0.0);
    }
    if (st.term == Term::Joint) {
        const int jd = m_joint0 + 3 * st.joint;
        x.w = {get(jd), get(jd + 1), get(jd + 2)};
    }
    x.slide_a = st.slide_a >= 0 ? T(get(m_slide0 + st.slide_a)) : T(0.0);
    x.slide_b = st.slide_b >= 0 ? T(get(m_slide0 + st.slide_b)) : T(0.0);
    return x;
}

// The rest state from the rest curve at the vertices' material coordinates. The rest curve is
// planar (z = 0) and its frames have m1 = z, so kappa1 and the twist vanish exactly and
// kappa2 = -kappa with the planar kappa = 2 (ta x tb)_z / (1 + ta . tb) (Bergou's measures on
// such frames, term by term): computed in 2D.
template <class T>
void RodNetwork::rest_state(const Stencil& st, const Vars<T>& x, T& len, T& k1, T& k2,
                            T& tw) const {
    const RestCurve& curve = m_curves[m_rods[st.rod].strand];
    using std::sqrt;
    struct P2 {
        T x, y;
    };
    auto rest_tangent = [&](int i, int j, T& l) {
        V3<T> a = curve.at(x.m[i]), b = curve.at(x.m[j]);
        T dx = b.x - a.x, dy = b.y - a.y;
        l = sqrt(dx * dx + dy * dy);
        return P2{dx / l, dy / l};
    };
    auto kappa = [](const P2& a, const P2& b) { return planar_curvature(a.x, a.y, b.x, b.y); };
    k1 = k2 = tw = T(0.0);
    switch (st.term) {
    case Term::Stretch:
        rest_tangent(0, 1, len);
        break;
    case Term::Bend: {
        T la, lb;
        const P2 ta = rest_tangent(0, 1, la), tb = rest_tangent(st.nv - 2, st.nv - 1, lb);
        len = 0.5 * (la + lb);
        k2 = -kappa(ta, tb);
        break;
    }
    case Term::Joint: {
        T le;
        const P2 te = rest_tangent(0, 1, le), tr{T(st.t_rest[0]), T(st.t_rest[1])};
        len = 0.5 * le;
        k2 = -(st.arriving ? kappa(te, tr) : kappa(tr, te));
        break;
    }
    default:
        len = T(1.0);
        break;
    }
}

namespace {

/// A rest edge's length and direction angle as jets over its ends' material coordinates
/// (variable 0: its start's, 1: its end's).
struct RestEdgeJets {
    Jet<2> len, angle;
};

// rest_edge_jets of the rest edge from material coordinate ma to mb of a curve, remembering
// the last edge this thread built: consecutive bend stencils along a rod share an edge, and
// consecutive edges a vertex (whose curve point is then reused). Keyed on the curve's id and
// the coordinates' values, so a hit is the same jets bit for bit.
const RestEdgeJets& memo_rest_edge(const RestCurve& curve, double ma, double mb) {
    struct Memo {
        std::uint64_t curve = 0;
        double ma = NAN, mb = NAN;
        RestPoint pb; ///< the end's curve point, a start's next time
        RestEdgeJets edge;
    };
    thread_local Memo memo;
    if (memo.curve == curve.id() && memo.ma == ma && memo.mb == mb)
        return memo.edge;
    auto point = [&](double m) {
        Vec2 p, d1, d2;
        curve.at_derivatives(m, p, d1, d2);
        return RestPoint{{p.x, p.y}, {d1.x, d1.y}, {d2.x, d2.y}};
    };
    const RestPoint pa = memo.curve == curve.id() && memo.mb == ma ? memo.pb : point(ma);
    memo.pb = point(mb);
    rest_edge_jets(pa, 0, memo.pb, 1, memo.edge.len, memo.edge.angle);
    memo.curve = curve.id();
    memo.ma = ma;
    memo.mb = mb;
    return memo.edge;
}

/// A two-variable jet's entries placed at variables i and j (distinct) of a Jet<4>.
Jet<4> placed(const Jet<2>& u, int i, int j) {
    Jet<4> r(u.v);
    r.g[i] = u.g[0];
    r.g[j] = u.g[1];
    r.h[i * (i + 1) / 2 + i] = u.h[0];
    r.h[std::max(i, j) * (std::max(i, j) + 1) / 2 + std::min(i, j)] = u.h[1];
    r.h[j * (j + 1) / 2 + j] = u.h[2];
    return r;
}

} // namespace

// rest_state's quantities as jets over the vertices' material coordinates (variable i: vertex
// i), in closed form from the rest curve's derivatives: the rest edges' lengths and direction
// angles (rest_edge_jets), the Voronoi length and kappa2 = -2 tan(phi / 2) of the turning angle
// phi between the rest tangents (planar_curvature).
void RodNetwork::rest_state_jets(const Stencil& st, const Vars<double>& x, Jet<4>* r) const {
    using J = Jet<4>;
    const RestCurve& curve = m_curves[m_rods[st.rod].strand];
    // The rest edge from stencil vertex i to j: its length and direction angle.
    auto rest_edge = [&](int i, int j, J& len, J& angle) {
        const RestEdgeJets& e = memo_rest_edge(curve, x.m[i], x.m[j]);
        len = placed(e.len, i, j);
        angle = placed(e.angle, i, j);
    };
    // kappa2 = -2 tan(phi / 2) of a turning angle phi (its value wrapped to (-pi, pi]).
    auto minus_kappa = [](J phi, double value) {
        phi.v = value;
        const double t = std::tan(0.5 * value), sec2 = 1 + t * t;
        return chain1(phi, -2 * t, -sec2, -t * sec2);
    };
    auto wrap = [](double a) { return std::atan2(std::sin(a), std::cos(a)); };
    r[0] = r[1] = r[2] = r[3] = J(0.0);
    J la, aa;
    switch (st.term) {
    case Term::Stretch:
        rest_edge(0, 1, r[0], aa);
        break;
    case Term::Bend: {
        J lb, ab;
        rest_edge(0, 1, la, aa);
        rest_edge(st.nv - 2, st.nv - 1, lb, ab);
        r[0] = 0.5 * (la + lb);
        r[2] = minus_kappa(ab - aa, wrap(ab.v - aa.v));
        break;
    }
    case Term::Joint: {
        rest_edge(0, 1, la, aa);
        r[0] = 0.5 * la;
        const double ar = std::atan2(st.t_rest[1], st.t_rest[0]);
        r[2] = st.arriving ? minus_kappa(-aa, wrap(ar - aa.v)) : minus_kappa(aa, wrap(aa.v - ar));
        break;
    }
    default:
        r[0] = J(1.0);
        break;
    }
}

// The planar kernels: the same energies for a planar state (z = 0, no twist, joint frames
// turned about z, reference d1 = z), where kappa1 = 0, the twist is 0 and kappa2 = -kappa with
// kappa = 2 (ta x tb)_z / (1 + ta . tb).
template <class T> T RodNetwork::planar_energy(const Stencil& st, const Vars<T>& x) const {
    const double E = m_section.youngs_modulus_mpa;
    const double EA = m_section.ea(), EI = E * m_section.i_in_plane();
    struct P2 {
        T x, y;
    };
    using std::sqrt;
    auto tangent = [&](const V3<T>& a, const V3<T>& b, T& l) {
        T dx = b.x - a.x, dy = b.y - a.y;
        l = sqrt(dx * dx + dy * dy);
        return P2{dx / l, dy / l};
    };
    auto kappa = [](const P2& a, const P2& b) { return planar_curvature(a.x, a.y, b.x, b.y); };
    const int last = st.nv - 1;
    // Rest state (k20 = -kappa at rest): cached where nothing slides.
    T len, k20;
    if (st.cached) {
        len = T(st.c_len);
        k20 = T(st.c_k2);
    } else {
        T k10, tw0;
        rest_state<T>(st, x, len, k10, k20, tw0);
    }
    switch (st.term) {
    case Term::Stretch: {
        T l;
        tangent(x.p[0], x.p[1], l);
        return stretch_energy(l, len, EA);
    }
    case Term::Bend: {
        T la, lb;
        P2 ta = tangent(x.p[0], x.p[1], la), tb = tangent(x.p[last - 1], x.p[last], lb);
        return planar_bend_energy(kappa(ta, tb), -k20, len, EI);
    }
    case Term::Joint: {
        T le;
        P2 te = tangent(x.p[0], x.p[1], le);
        const auto& R = m_joints[st.joint].rotation;
        double rx = R[0] * st.t_rest[0] + R[1] * st.t_rest[1];
        double ry = R[3] * st.t_rest[0] + R[4] * st.t_rest[1];
        using std::cos;
        using std::sin;
        T c = cos(x.w.z), sn = sin(x.w.z);
        P2 tj{c * rx - sn * ry, sn * rx + c * ry};
        return planar_bend_energy(st.arriving ? kappa(te, tj) : kappa(tj, te), -k20, len,
                                  m_options.joint_coupling * EI);
    }
    default:
        break;
    }
    return T(0.0);
}

bool RodNetwork::planar_state(const std::vector<double>& q) const {
    if (!m_allow_planar)
        return false;
    for (std::size_t i = 0; i < m_free_index.size(); ++i) {
        DofKind k = m_kind[m_free_index[i]];
        if (k == DofKind::Z || k == DofKind::Twist || k == DofKind::JointX || k == DofKind::JointY)
            return false;
    }
    for (std::size_t i = 0; i < m_nodes.size(); ++i)
        if (q[3 * i + 2] != 0)
            return false;
    for (std::size_t e = 0; e < m_edges.size(); ++e)
        if (q[m_twist0 + e] != 0 || std::abs(m_ref_d1[e][2] - 1.0) > 1e-14)
            return false;
    for (std::size_t j = 0; j < m_joints.size(); ++j) {
        const auto& R = m_joints[j].rotation;
        if (q[m_joint0 + 3 * j] != 0 || q[m_joint0 + 3 * j + 1] != 0 || R[2] != 0 || R[5] != 0 ||
            R[6] != 0 || R[7] != 0 || R[8] != 1.0)
            return false;
    }
    return true;
}

template <class T> T RodNetwork::stencil_energy(const Stencil& st, const Vars<T>& x) const {
    T e = unit_stencil_energy<T>(st, x);
    return st.stiff == 1 ? e : st.stiff * e;
}

template <class T> T RodNetwork::unit_stencil_energy(const Stencil& st, const Vars<T>& x) const {
    if (m_planar_now &&
        (st.term == Term::Stretch || st.term == Term::Bend || st.term == Term::Joint))
        return planar_energy<T>(st, x);
    const double E = m_section.youngs_modulus_mpa;
    const double EA = m_section.ea();
    const double EI_in = E * m_section.i_in_plane(), EI_out = E * m_section.i_out_of_plane();
    const double GJ = E / (2 * (1 + m_section.poisson)) * m_section.torsion_j();

    // Current material frame of the edge from vertex i to j (global edge e, twist theta).
    auto edge_frame = [&](int i, int j, int e, const T& theta) {
        return material_frame(x.p[i], x.p[j],
                              V3<double>{m_ref_t[e][0], m_ref_t[e][1], m_ref_t[e][2]},
                              V3<double>{m_ref_d1[e][0], m_ref_d1[e][1], m_ref_d1[e][2]}, theta);
    };
    // Rest state: cached where nothing slides, else a function of the sliding coordinates.
    T len, k10, k20, tw0;
    if (st.term == Term::Stretch || st.term == Term::Bend || st.term == Term::Joint) {
        if (st.cached) {
            len = T(st.c_len);
            k10 = T(st.c_k1);
            k20 = T(st.c_k2);
            tw0 = T(st.c_tw);
        } else {
            rest_state<T>(st, x, len, k10, k20, tw0);
        }
    }
    const RodStiffness stiff{EI_out, EI_in, GJ};
    auto bend_energy = [&](const Frame<T>& a, const Frame<T>& b) {
        return bend_twist_energy(a, b, k10, k20, tw0, len, stiff);
    };

    switch (st.term) {
    case Term::Stretch:
        return stretch_energy(norm(x.p[1] - x.p[0]), len, EA);
    case Term::Bend:
        return bend_energy(edge_frame(0, 1, st.edge[0], x.twist[0]),
                           edge_frame(st.nv - 2, st.nv - 1, st.edge[1], x.twist[1]));
    case Term::Joint: {
        Frame<T> e = edge_frame(0, 1, st.edge[0], x.twist[0]);
        const auto& R = m_joints[st.joint].rotation;
        auto rot = [&](const std::array<double, 3>& v) {
            return V3<double>{R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
                              R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
                              R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
        };
        Frame<T> f{rotate_by(x.w, rot(st.t_rest)), rotate_by(x.w, rot({0, 0, 1}))};
        return m_options.joint_coupling * (st.arriving ? bend_energy(e, f) : bend_energy(f, e));
    }
    case Term::SlideLimit: {
        T ma = T(st.s_a), mb = T(st.s_b);
        if (st.slide_a >= 0)
            ma = ma + x.slide_a;
        if (st.slide_b >= 0)
            mb = mb + x.slide_b;
        return sliding_limit_energy(mb - ma, st.gap, EA);
    }
    case Term::Regularizer:
        return sliding_regularizer_energy(x.slide_a, m_options.sliding_regularizer_n_per_mm);
    case Term::External:
    case Term::COUNT:
        break;
    }
    return T(0.0);
}

void RodNetwork::cache_rest_state(Stencil& st) const {
    auto get = [&](int d) { return m_q[d]; };
    rest_state<double>(st, gather_vars<double>(st, get), st.c_len, st.c_k1, st.c_k2, st.c_tw);
    st.cached = true;
}

// ---- evaluation ----

namespace {

// The chunks a pass over n stencils is split into on `threads` threads: one below 4000
// stencils, where a thread costs more than it saves.
int chunk_count(std::size_t n, int threads) {
    return threads <= 1 || n < 4000 ? 1 : threads;
}

// work(t, begin, end) over n items split among `chunks` threads, thread t > 0 of its own,
// 0 the caller: in blocks of 256 dealt round robin (block b to thread b mod chunks), since the
// stencils' costs vary along the list (a pattern's strands that slide come after those that
// do not, and cost more), so halves would not balance. The same split for the same count.
template <class Work> void in_chunks(std::size_t n, int chunks, const Work& work) {
    const auto c = static_cast<std::size_t>(chunks);
    if (c == 1) {
        work(0, 0, n);
        return;
    }
    constexpr std::size_t BLOCK = 256;
    on_threads(c, [&](std::size_t t) {
        for (std::size_t b = t * BLOCK; b < n; b += c * BLOCK)
            work(static_cast<int>(t), b, std::min(n, b + BLOCK));
    });
}

} // namespace

int RodNetwork::assembly_threads() const {
    return m_options.threads > 0
               ? m_options.threads
               : static_cast<int>(std::min(4u, std::max(1u, std::thread::hardware_concurrency())));
}

double RodNetwork::evaluate(const std::vector<double>& q, unsigned mask,
                            std::array<double, TERM_COUNT>* by_term) const {
    auto get = [&](int d) { return q[d]; };
    m_planar_now = planar_state(q);
    using Sums = std::array<double, TERM_COUNT>;
    // Summed in the thread's own variables, stored once: the threads' sums share a cache line
    // (at 6.5 x 10^5 DoFs, two threads took 24.8 ms against one's 20.5 ms while they were
    // added to in place).
    auto add_range = [&](std::size_t begin, std::size_t end, Sums& out) {
        Sums sum = out;
        for (std::size_t s = begin; s < end; ++s) {
            const Stencil& st = m_stencils[s];
            if (mask & (1u << static_cast<int>(st.term)))
                sum[static_cast<int>(st.term)] +=
                    stencil_energy<double>(st, gather_vars<double>(st, get));
        }
        out = sum;
    };
    // In the assembly's chunks, their sums added in chunk order (the same total for the same
    // thread count): the line search and the predictors evaluate several energies per Newton
    // iteration.
    const std::size_t ns = m_stencils.size();
    const int chunks = chunk_count(ns, assembly_threads());
    std::vector<Sums> part(static_cast<std::size_t>(chunks), Sums{});
    in_chunks(ns, chunks, [&](int t, std::size_t begin, std::size_t end) {
        add_range(begin, end, part[static_cast<std::size_t>(t)]);
    });
    Sums sum = part[0];
    for (std::size_t t = 1; t < part.size(); ++t)
        for (int k = 0; k < TERM_COUNT; ++k)
            sum[static_cast<std::size_t>(k)] += part[t][static_cast<std::size_t>(k)];
    if (mask & (1u << static_cast<int>(Term::External)))
        for (std::size_t i = 0; i < q.size(); ++i)
            if (m_load[i] != 0)
                sum[static_cast<int>(Term::External)] -= m_load[i] * q[i];
    if (by_term)
        *by_term = sum;
    double total = 0;
    for (double v : sum)
        total += v;
    return total;
}

std::vector<double> RodNetwork::edge_energies() const {
    auto get = [&](int d) { return m_q[d]; };
    m_planar_now = planar_state(m_q);
    std::vector<double> e(m_edges.size(), 0.0);
    for (const auto& st : m_stencils) {
        switch (st.term) {
        case Term::Stretch:
        case Term::Joint:
            e[m_rods[st.rod].first_edge + st.k] +=
                stencil_energy<double>(st, gather_vars<double>(st, get));
            break;
        case Term::Bend: {
            const double half = 0.5 * stencil_energy<double>(st, gather_vars<double>(st, get));
            e[st.edge[0]] += half;
            e[st.edge[1]] += half;
            break;
        }
        default:
            break;
        }
    }
    return e;
}

std::array<double, TERM_COUNT> RodNetwork::energy_by_term(const std::vector<double>& q) const {
    std::array<double, TERM_COUNT> t{};
    evaluate(q, ~0u, &t);
    return t;
}
double RodNetwork::energy_full(const std::vector<double>& q, unsigned mask) const {
    return evaluate(q, mask, nullptr);
}

static_assert(JET_MAX == 20, "network.hpp declares the stencil arrays with 20 entries");

template <int N, class Sink>
void RodNetwork::stencil_derivatives_n(const Stencil& st, const std::vector<double>& q,
                                       const std::array<int, JET_MAX>& local, int nseed,
                                       const std::array<int, JET_MAX>& seeded, Sink& sink) const {
    // Only the stencil's own DoFs are constructed (a union does not construct its members).
    union Storage {
        Storage() {}
        Jet<N> j[JET_MAX];
    } store;
    Jet<N>* vals = store.j;
    for (int i = 0; i < st.ndof; ++i)
        new (&vals[i])
            Jet<N>(local[i] >= 0 ? Jet<N>::variable(q[st.dof[i]], local[i]) : Jet<N>(q[st.dof[i]]));
    auto get = [&](int d) -> const Jet<N>& {
        for (int i = 0; i < st.ndof; ++i)
            if (st.dof[i] == d)
                return vals[i];
        throw std::logic_error("stencil DoF not gathered");
    };
    Jet<N> r = stencil_energy<Jet<N>>(st, gather_vars<Jet<N>>(st, get));
    // The lower triangle's first nseed rows are its first nseed (nseed + 1) / 2 entries.
    sink(nseed, seeded, r.g, r.h);
}

// Derivatives through a stencil's inputs (Vars) rather than its DoFs. Every input is linear in
// the DoFs (a position: its node's DoFs plus the macro strain times its periodic shift; a
// material coordinate: the slides either side weighted by lambda; an edge vector: the
// difference of two positions), so the inputs' gradient and Hessian map to the DoFs by the
// chain rule through that linear map J: g = J^T g_in, H = J^T H_in J. An InputRow is one row
// of J over the stencil's seeded DoFs.
struct RodNetwork::InputRow {
    int n = 0;
    int a[8]; ///< seeded (local) DoF indices
    double c[8];
    void add(int idx, double coef) {
        for (int i = 0; i < n; ++i)
            if (a[i] == idx) {
                c[i] += coef;
                return;
            }
        assert(n < 8);
        a[n] = idx;
        c[n++] = coef;
    }
};

/// A sliding limit's or the regulariser's input seeded in a jet: one of its sliding coordinates.
struct RodNetwork::Input {
    enum Kind : unsigned char { SlideA, SlideB } kind;
    double value = 0;
    InputRow row;
};

template <class T> T& RodNetwork::input_of(Vars<T>& x, const Input& in) {
    return in.kind == Input::SlideA ? x.slide_a : x.slide_b;
}

// The chain rule through the linear map from DoFs to inputs: g = J^T g_in, H = J^T H_in J
// (lower triangles), then to the sink in the stencil's seeded DoFs.
template <class Sink>
void RodNetwork::project_inputs(const InputRow* rows, int nin, const double* g_in,
                                const double* h_in, int nseed,
                                const std::array<int, JET_MAX>& seeded, Sink& sink) {
    double g[JET_MAX];
    double h[JET_MAX * (JET_MAX + 1) / 2];
    std::fill(g, g + nseed, 0.0); // only what the sink reads
    std::fill(h, h + nseed * (nseed + 1) / 2, 0.0);
    // H_in in full (symmetric): its entries read below without index arithmetic.
    double hf[JET_MAX][JET_MAX];
    for (int p = 0, k = 0; p < nin; ++p)
        for (int q = 0; q <= p; ++q, ++k)
            hf[p][q] = hf[q][p] = h_in[k];
    double t[JET_MAX][JET_MAX]; // H_in J, rows of the inputs
    for (int p = 0; p < nin; ++p) {
        for (int b = 0; b < nseed; ++b)
            t[p][b] = 0;
        const InputRow& rp = rows[p];
        for (int e = 0; e < rp.n; ++e)
            g[rp.a[e]] += rp.c[e] * g_in[p];
        if (rp.n == 0)
            continue;
        for (int q = 0; q < nin; ++q) {
            const double hpq = hf[p][q];
            if (hpq == 0)
                continue;
            const InputRow& rq = rows[q];
            for (int e = 0; e < rq.n; ++e)
                t[p][rq.a[e]] += hpq * rq.c[e];
        }
    }
    for (int p = 0; p < nin; ++p) {
        const InputRow& rp = rows[p];
        for (int e = 0; e < rp.n; ++e) {
            const int a = rp.a[e];
            const double c = rp.c[e];
            double* row = h + a * (a + 1) / 2;
            for (int b = 0; b <= a; ++b)
                row[b] += c * t[p][b];
        }
    }
    sink(nseed, seeded, g, h);
}

template <int N, class Sink>
void RodNetwork::reduced_derivatives_n(const Stencil& st, const Vars<double>& x0, const Input* in,
                                       int nin, int nseed, const std::array<int, JET_MAX>& seeded,
                                       Sink& sink) const {
    Vars<Jet<N>> x; // the sliding terms read only their sliding coordinates
    x.slide_a = Jet<N>(x0.slide_a);
    x.slide_b = Jet<N>(x0.slide_b);
    for (int k = 0; k < nin; ++k)
        input_of(x, in[k]) = Jet<N>::variable(in[k].value, k);
    const Jet<N> r = stencil_energy<Jet<N>>(st, x);

    InputRow rows[JET_MAX];
    for (int k = 0; k < nin; ++k)
        rows[k] = in[k].row;
    project_inputs(rows, nin, r.g, r.h, nseed, seeded, sink);
}

int RodNetwork::seed_of(const Stencil& st, const std::array<int, JET_MAX>& local, int dof) {
    for (int i = 0; i < st.ndof; ++i)
        if (st.dof[i] == dof)
            return local[i];
    return -1;
}

void RodNetwork::add_dof_row(InputRow& row, const Stencil& st,
                             const std::array<int, JET_MAX>& local, int dof, double coef) const {
    const int l = seed_of(st, local, dof);
    if (l >= 0 && coef != 0)
        row.add(l, coef);
}

// The position of stencil vertex i, times sign, into rows[0..comps) (x, y, z): its node's
// DoFs, plus the macro strain's share where the vertex is a periodic image (the map's three
// columns evaluated once for both in-plane components).
void RodNetwork::add_position_rows(InputRow* rows, int comps, const Stencil& st,
                                   const std::array<int, JET_MAX>& local, int i,
                                   double sign) const {
    const RodVertex& v = m_rods[st.rod].v[st.vtx[i]];
    for (int c = 0; c < comps; ++c)
        add_dof_row(rows[c], st, local, 3 * v.node + c, sign);
    if (macro_image(v))
        for (int j = 0; j < 3; ++j) {
            double cx = 0, cy = 0;
            macro_shift(
                v.shift, [&](int d) { return d == m_macro0 + j ? 1.0 : 0.0; }, cx, cy);
            add_dof_row(rows[0], st, local, m_macro0 + j, sign * cx);
            add_dof_row(rows[1], st, local, m_macro0 + j, sign * cy);
        }
}

void RodNetwork::add_material_row(InputRow& row, const Stencil& st,
                                  const std::array<int, JET_MAX>& local, int i) const {
    const RodVertex& v = m_rods[st.rod].v[st.vtx[i]];
    if (v.slide_a >= 0)
        add_dof_row(row, st, local, m_slide0 + v.slide_a, 1.0 - v.lambda);
    if (v.slide_b >= 0)
        add_dof_row(row, st, local, m_slide0 + v.slide_b, v.lambda);
}

template <class Sink>
void RodNetwork::reduced_derivatives(const Stencil& st, const std::vector<double>& q,
                                     const std::array<int, JET_MAX>& local, int nseed,
                                     const std::array<int, JET_MAX>& seeded, Sink& sink) const {
    auto get = [&](int d) { return q[d]; };
    const Vars<double> x0 = gather_vars<double>(st, get);
    if (closed_form_derivatives(st, x0, local, nseed, seeded, sink))
        return;
    // The sliding limits and the regulariser (the rod terms have closed forms): jets on their
    // one or two sliding coordinates.
    assert(st.rod < 0);
    Input in[2];
    int nin = 0;
    auto push = [&](Input::Kind kind, int slide, double value) {
        InputRow row;
        add_dof_row(row, st, local, m_slide0 + slide, 1.0);
        if (row.n == 0)
            return; // a fixed slide: a constant
        in[nin].kind = kind;
        in[nin].value = value;
        in[nin++].row = row;
    };
    if (st.slide_a >= 0)
        push(Input::SlideA, st.slide_a, x0.slide_a);
    if (st.slide_b >= 0)
        push(Input::SlideB, st.slide_b, x0.slide_b);
    reduced_derivatives_n<2>(st, x0, in, nin, nseed, seeded, sink);
}

namespace {

// edge_frame_jets, remembering the last frame this thread built: consecutive bend and joint
// stencils along a rod share an edge (the one between their vertices), so each edge's frame
// is built about once per pass instead of two or three times. Keyed on every argument's value,
// so a hit is the same frame bit for bit.
const FrameJets<4>& memo_edge_frame(const double* e, const std::array<double, 3>& ref_t,
                                    const std::array<double, 3>& ref_d1, double theta) {
    struct Memo {
        double key[10] = {NAN};
        FrameJets<4> frame;
    };
    thread_local Memo memo;
    const double key[10] = {e[0],     e[1],     e[2],      theta,     ref_t[0],
                            ref_t[1], ref_t[2], ref_d1[0], ref_d1[1], ref_d1[2]};
    bool hit = true;
    for (int i = 0; i < 10 && hit; ++i)
        hit = key[i] == memo.key[i];
    if (!hit) {
        memo.frame = edge_frame_jets(e, V3<double>{ref_t[0], ref_t[1], ref_t[2]},
                                     V3<double>{ref_d1[0], ref_d1[1], ref_d1[2]}, theta);
        std::copy(key, key + 10, memo.key);
    }
    return memo.frame;
}

// One DoF of a stencil of fixed structure (a bend or joint arm whose rest state is cached and
// whose vertices are no periodic images) as the inputs it moves: at most two, each by +1 or -1
// (an edge vector is its end vertex's position minus its start's).
struct DofInputs {
    int n;
    int in[2]; ///< ascending
    double sign[2];
};

// The DoFs of a stencil of fixed structure in the stencil's order (gather: its vertices'
// positions, three each, then its edges' twists, then a joint's rotation) over its inputs as
// closed_form_derivatives numbers them: per edge k from vertex k to k + 1 its vector (+1 at
// the end vertex, -1 at the start), in 3D followed by its twist, then a joint's rotation. In a
// planar state (m_planar_now) only the in-plane components and the rotation about z are
// inputs: the out-of-plane DoFs are never seeded there, and no input moves them (n = 0).
template <std::size_t N>
constexpr std::array<DofInputs, N> fixed_layout(int edges, bool joint, bool planar) {
    std::array<DofInputs, N> m{};
    const int comps = planar ? 2 : 3, stride = planar ? 2 : 4;
    auto add = [](DofInputs& d, int in, double sign) {
        d.in[d.n] = in;
        d.sign[d.n] = sign;
        ++d.n;
    };
    for (int v = 0; v <= edges; ++v)
        for (int c = 0; c < comps; ++c) {
            DofInputs& d = m[static_cast<std::size_t>(3 * v + c)];
            if (v > 0)
                add(d, stride * (v - 1) + c, 1.0);
            if (v < edges)
                add(d, stride * v + c, -1.0);
        }
    const int twist0 = 3 * (edges + 1), rotation0 = twist0 + edges;
    for (int k = 0; k < edges && !planar; ++k)
        add(m[static_cast<std::size_t>(twist0 + k)], stride * k + 3, 1.0);
    for (int c = 0; c < 3 && joint; ++c)
        if (!planar || c == 2)
            add(m[static_cast<std::size_t>(rotation0 + c)], stride * edges + (planar ? 0 : c), 1.0);
    return m;
}
constexpr auto BEND_DOFS = fixed_layout<11>(2, false, false);
constexpr auto JOINT_DOFS = fixed_layout<10>(1, true, false);
constexpr auto PLANAR_BEND_DOFS = fixed_layout<11>(2, false, true);
constexpr auto PLANAR_JOINT_DOFS = fixed_layout<10>(1, true, true);
// A bend's x1 moves the end of e0 and the start of e1; a joint arm's rotation is its last
// inputs.
static_assert(BEND_DOFS[3].n == 2 && BEND_DOFS[3].in[1] == 4 && BEND_DOFS[3].sign[1] == -1 &&
              BEND_DOFS[10].in[0] == 7 && JOINT_DOFS[9].in[0] == 6 &&
              PLANAR_BEND_DOFS[4].in[1] == 3 && PLANAR_BEND_DOFS[9].n == 0 &&
              PLANAR_JOINT_DOFS[9].in[0] == 2 && PLANAR_JOINT_DOFS[8].n == 0);

// The lower-triangle index of entry (p, q) of a symmetric matrix.
constexpr int lower_index(int p, int q) {
    return p >= q ? p * (p + 1) / 2 + q : q * (q + 1) / 2 + p;
}

// Entry (A, B) of J^T H_in J for the DoFs' columns MAP of J, unrolled at compile time: the sum
// over A's inputs p of sign_p (H_in J)[p][B], each a sum over B's inputs (project_inputs'
// products and sums, in its order).
template <const auto& MAP, std::size_t A, std::size_t B>
inline double projected_entry(const double* h_in) {
    constexpr DofInputs a = MAP[A], b = MAP[B];
    if constexpr (a.n == 0 || b.n == 0) { // a DoF no input moves (never seeded)
        return 0.0;
    } else {
        auto column = [&](auto I) { // (H_in J)[a.in[I]][B]
            constexpr int p = a.in[decltype(I)::value];
            double t = 0;
            t += h_in[lower_index(p, b.in[0])] * b.sign[0];
            if constexpr (b.n > 1)
                t += h_in[lower_index(p, b.in[1])] * b.sign[1];
            return t;
        };
        double h = 0;
        h += a.sign[0] * column(std::integral_constant<int, 0>{});
        if constexpr (a.n > 1)
            h += a.sign[1] * column(std::integral_constant<int, 1>{});
        return h;
    }
}

// The row of lower-triangle entry t (its column: t - row (row + 1) / 2).
constexpr std::size_t lower_row(std::size_t t) {
    std::size_t r = 0;
    while ((r + 1) * (r + 2) / 2 <= t)
        ++r;
    return r;
}

template <const auto& MAP, std::size_t... A>
inline void projected_gradient(const double* g_in, double* g, std::index_sequence<A...>) {
    auto entry = [&](auto a) {
        constexpr DofInputs d = MAP[decltype(a)::value];
        double v = 0;
        if constexpr (d.n > 0)
            v += d.sign[0] * g_in[d.in[0]];
        if constexpr (d.n > 1)
            v += d.sign[1] * g_in[d.in[1]];
        return v;
    };
    ((g[A] = entry(std::integral_constant<std::size_t, A>{})), ...);
}

template <const auto& MAP, std::size_t... T>
inline void projected_hessian(const double* h_in, double* h, std::index_sequence<T...>) {
    ((h[T] = projected_entry<MAP, lower_row(T), T - lower_row(T) * (lower_row(T) + 1) / 2>(h_in)),
     ...);
}

// project_inputs for a stencil of fixed structure: g = J^T g_in and H = J^T H_in J over every
// DoF of the stencil (MAP: its DoFs' columns of J; h_in the inputs' lower triangle), then those
// seeded (local: each DoF's seeded index or -1, ascending where not -1). The same products and
// sums in the same order as project_inputs, so the same values bit for bit.
template <const auto& MAP, class Sink>
void project_fixed(const double* g_in, const double* h_in, const std::array<int, JET_MAX>& local,
                   int nseed, const std::array<int, JET_MAX>& seeded, Sink& sink) {
    constexpr std::size_t N = MAP.size();
    double g[JET_MAX], h[JET_MAX * (JET_MAX + 1) / 2];
    projected_gradient<MAP>(g_in, g, std::make_index_sequence<N>{});
    projected_hessian<MAP>(h_in, h, std::make_index_sequence<N*(N + 1) / 2>{});
    if (nseed == static_cast<int>(N)) { // every DoF free: the seeded order is the stencil's
        sink(nseed, seeded, g, h);
        return;
    }
    for (std::size_t a = 0, t = 0, s = 0; a < N; ++a) {
        assert(MAP[a].n > 0 || local[a] < 0);
        if (local[a] < 0) {
            t += a + 1;
            continue;
        }
        g[local[a]] = g[a];
        for (std::size_t b = 0; b <= a; ++b, ++t)
            if (local[b] >= 0)
                h[s++] = h[t];
    }
    sink(nseed, seeded, g, h);
}

} // namespace

// A stretching stencil whose rest length is cached and whose ends are not periodic images:
// E(l) = stiff EA (l / L - 1)^2 L / 2 of its edge vector e = x1 - x0 in closed form (gradient
// E' t, Hessian E' (I - t t^T) / l + E'' t t^T), straight to its two nodes' DoFs, whose map
// from e is +1 and -1 per component.
template <class Sink>
void RodNetwork::stretch_derivatives(const Stencil& st, const Vars<double>& x0,
                                     const std::array<int, JET_MAX>& local, int comps, int nseed,
                                     const std::array<int, JET_MAX>& seeded, Sink& sink) const {
    int sa[3], sb[3]; // the seeded indices of the nodes' DoFs (-1: fixed)
    const Rod& rod = m_rods[st.rod];
    for (int c = 0; c < comps; ++c) {
        sa[c] = seed_of(st, local, 3 * rod.v[st.vtx[0]].node + c);
        sb[c] = seed_of(st, local, 3 * rod.v[st.vtx[1]].node + c);
    }
    const V3<double> d = x0.p[1] - x0.p[0];
    const double e[3] = {d.x, d.y, d.z};
    double l2 = 0;
    for (int c = 0; c < comps; ++c)
        l2 += e[c] * e[c];
    const double l = std::sqrt(l2), L = st.c_len, k = st.stiff * m_section.ea();
    const double f1 = k * (l / L - 1.0), f2 = k / L; // E', E''
    double g[JET_MAX];
    double h[JET_MAX * (JET_MAX + 1) / 2];
    std::fill(g, g + nseed, 0.0);
    std::fill(h, h + nseed * (nseed + 1) / 2, 0.0);
    auto add = [&](int r, int c, double v) {
        if (r >= 0 && c >= 0)
            add_lower(h, r, c, v);
    };
    double he[3][3];
    for (int c = 0; c < comps; ++c) {
        const double gc = f1 * e[c] / l;
        if (sb[c] >= 0)
            g[sb[c]] += gc;
        if (sa[c] >= 0)
            g[sa[c]] -= gc;
        for (int r = 0; r <= c; ++r) {
            const double tt = e[c] * e[r] / l2;
            he[c][r] = he[r][c] = f1 * ((c == r ? 1.0 : 0.0) - tt) / l + f2 * tt;
        }
    }
    for (int c = 0; c < comps; ++c) {
        for (int r = 0; r <= c; ++r) { // the two nodes' own blocks
            add(sb[c], sb[r], he[c][r]);
            add(sa[c], sa[r], he[c][r]);
        }
        for (int r = 0; r < comps; ++r) // between them
            add(sb[c], sa[r], -he[c][r]);
    }
    sink(nseed, seeded, g, h);
}

// The stretching, bending-twisting and joint kernels by composition (closed_form.hpp): planar
// states, and 3D stencils whose rest state is cached (nothing slides). Inputs are edge vectors
// (rows: the end vertex's position minus the start's), twists, the joint rotation and, where
// the rest state is not cached, the material coordinates. False where it does not apply.
template <class Sink>
bool RodNetwork::closed_form_derivatives(const Stencil& st, const Vars<double>& x0,
                                         const std::array<int, JET_MAX>& local, int nseed,
                                         const std::array<int, JET_MAX>& seeded, Sink& sink) const {
    if (!(st.term == Term::Stretch || st.term == Term::Bend || st.term == Term::Joint))
        return false;
    const bool planar = m_planar_now;
    const int comps = planar ? 2 : 3;
    // A periodic image's position carries the macro strain: by the input rows below.
    const Rod& rod = m_rods[st.rod];
    if (st.term == Term::Stretch && st.cached && !macro_image(rod.v[st.vtx[0]]) &&
        !macro_image(rod.v[st.vtx[1]])) {
        stretch_derivatives(st, x0, local, comps, nseed, seeded, sink);
        return true;
    }
    InputRow rows[JET_MAX];
    int nin = 0;
    double e[2][3];
    int ie[2][3];
    // The common case, a bend or joint arm of fixed structure: its rest state cached, its
    // vertices no periodic images and on distinct nodes, its edges distinct (all its DoFs
    // distinct). Its inputs are numbered as below but without rows of J: project_fixed maps
    // them to its DoFs by a table (BEND_DOFS and the rest).
    bool fixed =
        (st.term == Term::Bend || st.term == Term::Joint) && st.cached && st.nv <= 3 &&
        st.ndof == static_cast<int>(st.term == Term::Bend ? BEND_DOFS.size() : JOINT_DOFS.size());
    for (int i = 0; fixed && i < st.nv; ++i)
        fixed = !macro_image(rod.v[st.vtx[i]]);
    // Edge vector number k from stencil vertex i0 to i1.
    auto edge_input = [&](int k, int i0, int i1) {
        const V3<double> d = x0.p[i1] - x0.p[i0];
        const double dv[3] = {d.x, d.y, d.z};
        if (!fixed) {
            add_position_rows(rows + nin, comps, st, local, i1, 1.0);
            add_position_rows(rows + nin, comps, st, local, i0, -1.0);
        }
        for (int c = 0; c < comps; ++c) {
            e[k][c] = dv[c];
            ie[k][c] = nin++;
        }
    };
    // An input that is one DoF (a twist, a joint's rotation component).
    auto dof_input = [&](int dof) {
        if (!fixed)
            add_dof_row(rows[nin], st, local, dof, 1.0);
        return nin++;
    };
    auto twist_input = [&](int slot) { return dof_input(m_twist0 + st.edge[slot]); };
    const double E = m_section.youngs_modulus_mpa;
    const double EA = m_section.ea(), EI_in = E * m_section.i_in_plane();
    const int last = st.nv - 1;
    // The most inputs a kernel here has: a 3D bend's two edge vectors and twists (8) and, where
    // the rest state is not cached, a material coordinate per vertex (a joint has 7 and two).
    constexpr int MAX_INPUTS = 8 + static_cast<int>(std::tuple_size_v<decltype(Stencil::vtx)>);
    // The inputs' gradient and Hessian, cleared as far as the final inputs reach just before
    // the kernel adds into them (cleared()).
    double g_in[MAX_INPUTS];
    double h_in[MAX_INPUTS * (MAX_INPUTS + 1) / 2];
    auto cleared = [&] {
        assert(nin <= MAX_INPUTS);
        std::fill(g_in, g_in + nin, 0.0);
        std::fill(h_in, h_in + nin * (nin + 1) / 2, 0.0);
    };
    auto project = [&](const InputRow* r, int n, const double* g, const double* h) {
        assert(n <= MAX_INPUTS);
        project_inputs(r, n, g, h, nseed, seeded, sink);
    };
    // The bends' and joint arms' derivatives in their inputs to the DoFs: by the rows of J, or
    // by the table of a fixed structure.
    auto projected = [&] {
        const bool bend = st.term == Term::Bend;
        if (!fixed)
            project(rows, nin, g_in, h_in);
        else if (planar && bend)
            project_fixed<PLANAR_BEND_DOFS>(g_in, h_in, local, nseed, seeded, sink);
        else if (planar)
            project_fixed<PLANAR_JOINT_DOFS>(g_in, h_in, local, nseed, seeded, sink);
        else if (bend)
            project_fixed<BEND_DOFS>(g_in, h_in, local, nseed, seeded, sink);
        else
            project_fixed<JOINT_DOFS>(g_in, h_in, local, nseed, seeded, sink);
    };

    // Where the rest state is not cached, its quantities (rest length, curvatures, twist,
    // Voronoi length) are intermediates: jets over the vertices' material coordinates.
    int im[4] = {-1, -1, -1, -1};
    Partial rest[4]; // length, kappa1, kappa2, twist at rest
    auto rest_inputs = [&] {
        for (int i = 0; i < st.nv; ++i) {
            im[i] = nin;
            add_material_row(rows[nin++], st, local, i);
        }
        Jet<4> r[4];
        rest_state_jets(st, x0, r);
        for (int k = 0; k < 4; ++k) {
            rest[k] = partial_of(r[k], im);
            rest[k].n = st.nv;
        }
    };
    if (st.term == Term::Stretch) {
        edge_input(0, 0, 1);
        Partial z[2];
        z[0] = planar ? length_partial<2>(e[0], ie[0]) : length_partial<3>(e[0], ie[0]);
        if (st.cached) {
            const Jet<1> l = Jet<1>::variable(z[0].v, 0);
            cleared();
            compose<1>(st.stiff * stretch_energy(l, Jet<1>(st.c_len), EA), z, g_in, h_in);
        } else {
            rest_inputs();
            z[1] = rest[0];
            const Jet<2> l = Jet<2>::variable(z[0].v, 0), L = Jet<2>::variable(z[1].v, 1);
            cleared();
            compose<2>(st.stiff * stretch_energy(l, L, EA), z, g_in, h_in);
        }
        project(rows, nin, g_in, h_in);
        return true;
    }
    if (planar) {
        edge_input(0, 0, 1);
        if (st.term == Term::Bend)
            edge_input(1, last - 1, last);
        int iw = -1;
        if (st.term == Term::Joint)
            iw = dof_input(m_joint0 + 3 * st.joint + 2);
        if (!st.cached)
            rest_inputs();
        // The turning angle phi between the two tangents (kappa = 2 tan(phi / 2)).
        Partial z[3];
        Partial& phi = z[0];
        double ei = EI_in;
        {
            if (st.term == Term::Bend) {
                const Partial a = angle_partial(e[0][0], e[0][1], ie[0][0], ie[0][1]);
                const Partial b = angle_partial(e[1][0], e[1][1], ie[1][0], ie[1][1]);
                phi.n = 4;
                for (int i = 0; i < 2; ++i) {
                    phi.idx[i] = a.idx[i];
                    phi.idx[2 + i] = b.idx[i];
                    phi.g[i] = -a.g[i];
                    phi.g[2 + i] = b.g[i];
                }
                for (double& v : phi.h)
                    v = 0;
                phi.h[0] = -a.h[0], phi.h[1] = -a.h[1], phi.h[2] = -a.h[2];
                phi.h[5] = b.h[0], phi.h[8] = b.h[1], phi.h[9] = b.h[2];
                phi.v = std::atan2(e[0][0] * e[1][1] - e[0][1] * e[1][0],
                                   e[0][0] * e[1][0] + e[0][1] * e[1][1]);
            } else {
                const auto& R = m_joints[st.joint].rotation;
                const double rx = R[0] * st.t_rest[0] + R[1] * st.t_rest[1];
                const double ry = R[3] * st.t_rest[0] + R[4] * st.t_rest[1];
                const double c = std::cos(x0.w.z), sn = std::sin(x0.w.z);
                const double jx = c * rx - sn * ry, jy = sn * rx + c * ry;
                const Partial a = angle_partial(e[0][0], e[0][1], ie[0][0], ie[0][1]);
                const double sign = st.arriving ? 1.0 : -1.0; // arriving: joint angle - edge's
                phi.n = 3;
                phi.idx[0] = a.idx[0], phi.idx[1] = a.idx[1], phi.idx[2] = iw;
                phi.g[0] = -sign * a.g[0], phi.g[1] = -sign * a.g[1], phi.g[2] = sign;
                for (double& v : phi.h)
                    v = 0;
                phi.h[0] = -sign * a.h[0], phi.h[1] = -sign * a.h[1], phi.h[2] = -sign * a.h[2];
                const double ex = e[0][0], ey = e[0][1];
                phi.v = st.arriving ? std::atan2(ex * jy - ey * jx, ex * jx + ey * jy)
                                    : std::atan2(jx * ey - jy * ex, jx * ex + jy * ey);
                ei *= m_options.joint_coupling;
            }
        }
        // planar_bend_energy of kappa = 2 tan(phi / 2); kappa at rest = -kappa2 of the rest
        // state (its frames have m1 = z).
        if (st.cached) {
            const Jet<1> p = Jet<1>::variable(phi.v, 0);
            const Jet<1> kappa = 2.0 * sin(0.5 * p) / cos(0.5 * p);
            cleared();
            compose<1>(st.stiff * planar_bend_energy(kappa, Jet<1>(-st.c_k2), Jet<1>(st.c_len), ei),
                       z, g_in, h_in);
        } else {
            z[1] = rest[2];
            z[2] = rest[0];
            const Jet<3> p = Jet<3>::variable(phi.v, 0), k2 = Jet<3>::variable(z[1].v, 1),
                         l = Jet<3>::variable(z[2].v, 2);
            const Jet<3> kappa = 2.0 * sin(0.5 * p) / cos(0.5 * p);
            cleared();
            compose<3>(st.stiff * planar_bend_energy(kappa, -k2, l, ei), z, g_in, h_in);
        }
        projected();
        return true;
    }

    // 3D.
    const double EI_out = E * m_section.i_out_of_plane();
    const double GJ = E / (2 * (1 + m_section.poisson)) * m_section.torsion_j();
    // The material frame of edge k (inputs: its vector and twist) as jets in 4 variables.
    auto edge_frame = [&](int k, int slot) -> const FrameJets<4>& {
        const int eg = st.edge[slot];
        return memo_edge_frame(e[k], m_ref_t[eg], m_ref_d1[eg], x0.twist[slot]);
    };
    // Where the rest state is cached, F(D) composes with the two frames directly
    // (bend_twist_of_frames); otherwise the dots are intermediates beside the rest state's.
    auto frames_energy = [&](const auto& fa, const int* ia, const auto& fb, const int* ib,
                             double scale, Partial* D) {
        if (!st.cached) {
            frame_dots(fa, ia, fb, ib, D);
            return;
        }
        const V3<double> at = value_of(fa.t), a1 = value_of(fa.m1), a2 = value_of(fa.m2);
        const V3<double> bt = value_of(fb.t), b1 = value_of(fb.m1), b2 = value_of(fb.m2);
        const double dv[7] = {dot(at, bt), dot(a1, bt), dot(at, b1), dot(a2, bt),
                              dot(at, b2), dot(a1, b1), dot(a1, b2)};
        const Jet<7> F = bend_twist_of_dots_derivatives(dv, st.c_k1, st.c_k2, st.c_tw, st.c_len,
                                                        EI_out, EI_in, GJ, scale);
        cleared();
        bend_twist_of_frames(F, fa, ia, fb, ib, g_in, h_in);
    };
    // A joint's frame vectors: the strand's rest ones turned by the joint's rotation.
    auto joint_rotated = [&](const std::array<double, 3>& v) {
        const auto& R = m_joints[st.joint].rotation;
        return V3<double>{R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
                          R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
                          R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
    };
    Partial D[11]; // the seven frame dot products, then the rest quantities if not cached
    double scale = st.stiff;
    if (st.term == Term::Bend) {
        edge_input(0, 0, 1);
        const int ia[4] = {ie[0][0], ie[0][1], ie[0][2], twist_input(0)};
        edge_input(1, last - 1, last);
        const int ib[4] = {ie[1][0], ie[1][1], ie[1][2], twist_input(1)};
        // In the rod's order, the first frame the last stencil's second (memo_edge_frame).
        // fa copied (the memo holds one frame), fb read in place.
        const FrameJets<4> fa = edge_frame(0, 0);
        const FrameJets<4>& fb = edge_frame(1, 1);
        frames_energy(fa, ia, fb, ib, scale, D);
    } else {
        edge_input(0, 0, 1);
        const int ia[4] = {ie[0][0], ie[0][1], ie[0][2], twist_input(0)};
        int iw[3];
        for (int c = 0; c < 3; ++c)
            iw[c] = dof_input(m_joint0 + 3 * st.joint + c);
        const FrameJets<3> fj =
            joint_frame_jets(joint_rotated(st.t_rest), joint_rotated({0, 0, 1}), x0.w);
        const FrameJets<4>& fe = edge_frame(0, 0);
        scale *= m_options.joint_coupling;
        if (st.arriving)
            frames_energy(fe, ia, fj, iw, scale, D);
        else
            frames_energy(fj, iw, fe, ia, scale, D);
    }
    if (!st.cached) {
        rest_inputs();
        // The Voronoi length is half the two rest edges (Bend) or the half edge (Joint): the
        // rest state's own length.
        D[7] = rest[1];
        D[8] = rest[2];
        D[9] = rest[3];
        D[10] = rest[0];
        double dv[11];
        for (int k = 0; k < 11; ++k)
            dv[k] = D[k].v;
        cleared();
        compose<11>(bend_twist_of_dots_rest_derivatives(dv, EI_out, EI_in, GJ, scale), D, g_in,
                    h_in);
    }
    projected();
    return true;
}

// The stencil's free DoFs (all where to_free is null) in its order: local[i], DoF i's index
// among them or -1; seeded, their DoFs. Returns how many.
int RodNetwork::seed_dofs(const Stencil& st, const std::vector<int>* to_free,
                          std::array<int, JET_MAX>& local, std::array<int, JET_MAX>& seeded) {
    int nseed = 0;
    for (int i = 0; i < st.ndof; ++i) {
        const bool is_free = !to_free || (*to_free)[st.dof[i]] >= 0;
        local[i] = is_free ? nseed : -1;
        if (is_free)
            seeded[nseed++] = st.dof[i];
    }
    return nseed;
}

// Evaluates one stencil's gradient and Hessian in its free DoFs (all DoFs when to_free is
// null) with the smallest jet that holds them; sink(n, dofs, grad, lower-triangle Hessian).
template <class Sink>
void RodNetwork::stencil_derivatives(const Stencil& st, const std::vector<double>& q,
                                     const std::vector<int>* to_free, Sink&& sink) const {
    std::array<int, JET_MAX> local{}, seeded{};
    const int nseed = seed_dofs(st, to_free, local, seeded);
    if (m_reference_derivatives) {
        if (nseed <= 4)
            stencil_derivatives_n<4>(st, q, local, nseed, seeded, sink);
        else if (nseed <= 8)
            stencil_derivatives_n<8>(st, q, local, nseed, seeded, sink);
        else if (nseed <= 12)
            stencil_derivatives_n<12>(st, q, local, nseed, seeded, sink);
        else if (nseed <= 16)
            stencil_derivatives_n<16>(st, q, local, nseed, seeded, sink);
        else
            stencil_derivatives_n<JET_MAX>(st, q, local, nseed, seeded, sink);
        return;
    }
    reduced_derivatives(st, q, local, nseed, seeded, sink);
}

std::vector<double> RodNetwork::gradient_full(const std::vector<double>& q, unsigned mask) {
    m_planar_now = false; // every DoF is seeded, out-of-plane ones included
    std::vector<double> g(q.size(), 0.0);
    for (const auto& st : m_stencils) {
        if (!(mask & (1u << static_cast<int>(st.term))))
            continue;
        stencil_derivatives(st, q, nullptr,
                            [&](int ns, const auto& seeded, const double* sg, const double*) {
                                for (int i = 0; i < ns; ++i)
                                    g[seeded[i]] += sg[i];
                            });
    }
    if (mask & (1u << static_cast<int>(Term::External)))
        for (std::size_t i = 0; i < q.size(); ++i)
            g[i] -= m_load[i];
    return g;
}

std::vector<double> RodNetwork::gradient_change(const std::vector<double>& dq) {
    if (dq.size() != m_q.size())
        throw std::invalid_argument("gradient_change: the motion has " + std::to_string(dq.size()) +
                                    " entries, the network " + std::to_string(m_q.size()) +
                                    " DoFs");
    if (m_pattern_dirty)
        build_pattern();
    std::vector<double> dg(m_free_index.size(), 0.0), moved = m_q;
    for (std::size_t i = 0; i < dq.size(); ++i)
        moved[i] += dq[i];
    const bool planar_here = planar_state(m_q), planar_moved = planar_state(moved);
    for (const auto& st : m_stencils) {
        bool reads = false;
        for (int i = 0; i < st.ndof && !reads; ++i)
            reads = dq[st.dof[i]] != 0;
        if (!reads)
            continue;
        for (const auto& [q, sign, planar] :
             {std::tuple{&moved, 1.0, planar_moved}, std::tuple{&m_q, -1.0, planar_here}}) {
            m_planar_now = planar;
            stencil_derivatives(st, *q, &m_full_to_free,
                                [&](int n, const auto& seeded, const double* sg, const double*) {
                                    for (int i = 0; i < n; ++i)
                                        dg[m_full_to_free[seeded[i]]] += sign * sg[i];
                                });
        }
    }
    return dg;
}

double RodNetwork::partial_derivative(int dof) const {
    DofKind k = m_kind[dof];
    m_planar_now = planar_state(m_q) && k != DofKind::Z && k != DofKind::Twist &&
                   k != DofKind::JointX && k != DofKind::JointY;
    std::vector<int> only(m_q.size(), -1);
    only[dof] = 0;
    double d = 0;
    for (const auto& st : m_stencils) {
        bool has = false;
        for (int i = 0; i < st.ndof && !has; ++i)
            has = st.dof[i] == dof;
        if (!has)
            continue;
        stencil_derivatives(st, m_q, &only,
                            [&](int, const auto&, const double* sg, const double*) { d += sg[0]; });
    }
    return d - m_load[dof];
}

std::vector<double> RodNetwork::hessian_full_dense(const std::vector<double>& q, unsigned mask) {
    m_planar_now = false;
    std::size_t n = q.size();
    std::vector<double> H(n * n, 0.0);
    for (const auto& st : m_stencils) {
        if (!(mask & (1u << static_cast<int>(st.term))))
            continue;
        stencil_derivatives(st, q, nullptr,
                            [&](int ns, const auto& seeded, const double*, const double* sh) {
                                for (int i = 0, k = 0; i < ns; ++i)
                                    for (int j = 0; j <= i; ++j, ++k) {
                                        H[seeded[i] * n + seeded[j]] += sh[k];
                                        if (i != j)
                                            H[seeded[j] * n + seeded[i]] += sh[k];
                                    }
                            });
    }
    return H;
}

bool RodNetwork::local_hessians(const std::vector<char>& seed, const LocalHessianSink& sink) const {
    std::vector<std::array<std::array<int, 2>, JET_MAX>> cells(m_stencils.size());
    for (std::size_t s = 0; s < m_stencils.size(); ++s)
        if (!dof_cells(m_stencils[s], cells[s]))
            return false;
    std::vector<int> to_seed(m_q.size(), -1);
    for (std::size_t i = 0; i < m_q.size(); ++i)
        if (i < seed.size() && seed[i])
            to_seed[i] = static_cast<int>(i);
    m_planar_now = false; // out-of-plane DoFs are seeded
    for (std::size_t s = 0; s < m_stencils.size(); ++s) {
        const Stencil& st = m_stencils[s];
        stencil_derivatives(st, m_q, &to_seed,
                            [&](int n, const auto& seeded, const double*, const double* h) {
                                std::array<std::array<int, 2>, JET_MAX> c;
                                for (int i = 0; i < n; ++i)
                                    for (int j = 0; j < st.ndof; ++j)
                                        if (st.dof[j] == seeded[i])
                                            c[i] = cells[s][j];
                                sink(n, seeded.data(), c.data(), h);
                            });
    }
    return true;
}

// An assembly pass: per_stencil(st, sink) feeds each stencil's gradient and Hessian in its free
// DoFs to sink(n, seeded, g, h), which adds them at the DoFs' free indices and the stencil's
// CSC slots.
template <class PerStencil>
void RodNetwork::assemble(std::vector<double>& grad, std::vector<double>& hess,
                          const PerStencil& per_stencil) {
    if (m_pattern_dirty)
        build_pattern();
    m_planar_now = planar_state(m_q);
    const std::size_t ns = m_stencils.size(), nf = m_free_index.size(), nnz = m_pattern.row.size();
    auto assemble_range = [&](std::size_t begin, std::size_t end, double* g, double* h) {
        for (std::size_t s = begin; s < end; ++s) {
            if (!(m_assembly_mask & (1u << static_cast<int>(m_stencils[s].term))))
                continue;
            const int* sl = m_slots.of(s);
            per_stencil(m_stencils[s],
                        [&](int n, const auto& seeded, const double* sg, const double* sh) {
                            for (int i = 0; i < n; ++i)
                                g[m_full_to_free[seeded[i]]] += sg[i];
                            for (int k = 0, e = n * (n + 1) / 2; k < e; ++k)
                                h[sl[k]] += sh[k];
                        });
        }
    };
    // Stencils split among the threads (in_chunks), each into its own buffers (kept between
    // calls: no fresh pages per iteration), zeroed and summed by ranges on the same threads
    // (2 x 51 MB at the 100 x 100 pull's size, a sixth of its assembly on one thread).
    const int chunks = chunk_count(ns, assembly_threads());
    auto& g = m_thread_grad;
    auto& h = m_thread_hess;
    g.resize(static_cast<std::size_t>(chunks - 1));
    h.resize(static_cast<std::size_t>(chunks - 1));
    grad.assign(nf, 0.0);
    hess.resize(nnz);
    for (int t = 0; t + 1 < chunks; ++t) {
        g[t].assign(nf, 0.0);
        h[t].resize(nnz);
    }
    in_ranges(nnz, static_cast<std::size_t>(chunks), [&](std::size_t begin, std::size_t end) {
        std::fill(hess.begin() + static_cast<std::ptrdiff_t>(begin),
                  hess.begin() + static_cast<std::ptrdiff_t>(end), 0.0);
        for (auto& ht : h)
            std::fill(ht.begin() + static_cast<std::ptrdiff_t>(begin),
                      ht.begin() + static_cast<std::ptrdiff_t>(end), 0.0);
    });
    in_chunks(ns, chunks, [&](int t, std::size_t begin, std::size_t end) {
        assemble_range(begin, end, t == 0 ? grad.data() : g[t - 1].data(),
                       t == 0 ? hess.data() : h[t - 1].data());
    });
    for (int t = 0; t + 1 < chunks; ++t)
        for (std::size_t i = 0; i < nf; ++i)
            grad[i] += g[t][i];
    in_ranges(nnz, static_cast<std::size_t>(chunks), [&](std::size_t begin, std::size_t end) {
        for (const auto& ht : h) // the same sums, in the same order, as on one thread
            for (std::size_t k = begin; k < end; ++k)
                hess[k] += ht[k];
    });
    for (std::size_t i = 0; i < nf; ++i)
        grad[i] -= m_load[m_free_index[i]];
}

void RodNetwork::derivatives(std::vector<double>& grad, std::vector<double>& hess) {
    assemble(grad, hess, [&](const Stencil& st, const auto& sink) {
        stencil_derivatives(st, m_q, &m_full_to_free, sink);
    });
}

void RodNetwork::assembly_traffic(std::vector<double>& grad, std::vector<double>& hess) {
    static const std::array<double, JET_MAX*(JET_MAX + 1) / 2> ones = [] {
        std::array<double, JET_MAX*(JET_MAX + 1) / 2> a;
        a.fill(1.0);
        return a;
    }();
    assemble(grad, hess, [&](const Stencil& st, const auto& sink) {
        std::array<int, JET_MAX> local{}, seeded{};
        sink(seed_dofs(st, &m_full_to_free, local, seeded), seeded, ones.data(), ones.data());
    });
}

} // namespace pdw::sim

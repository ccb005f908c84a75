// Rod-network energies (stretch, bend-twist, fused joints, sliding limits, regulariser, loads)
// and their assembly into a gradient and a sparse Hessian over the free DoFs.
#include "sim/network.hpp"

#include "sim/energies.hpp"
#include "sim/rest_curve.hpp"
#include "sim/rod_math.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <new>
#include <stdexcept>
#include <thread>

namespace pdw::sim {

const char* to_string(Term t) {
    switch (t) {
    case Term::Stretch:
        return "stretch";
    case Term::Bend:
        return "bend_twist";
    case Term::Joint:
        return "fused_joints";
    case Term::SlideLimit:
        return "sliding_limits";
    case Term::Regularizer:
        return "sliding_regularizer";
    case Term::External:
        return "external";
    case Term::COUNT:
        break;
    }
    return "?";
}

double Section::area() const {
    return PI * width_mm * height_mm / 4;
}
double Section::i_in_plane() const {
    return PI * height_mm * width_mm * width_mm * width_mm / 64;
}
double Section::i_out_of_plane() const {
    return PI * width_mm * height_mm * height_mm * height_mm / 64;
}
double Section::torsion_j() const {
    double a = width_mm / 2, b = height_mm / 2;
    return PI * a * a * a * b * b * b / (a * a + b * b);
}

struct RodNetwork::Stencil {
    Term term = Term::Stretch;
    int rod = -1;
    int k = -1;     ///< Stretch / Arm: edge index within the rod; Bend: vertex index
    int joint = -1; ///< Arm
    bool arriving = false;
    std::array<double, 3> t_rest{}; ///< Arm: the strand's rest tangent at the joint (forward)
    int slide_a = -1, slide_b = -1; ///< SlideLimit / Regularizer
    double s_a = 0, s_b = 0;
    std::array<int, JET_MAX> dof{};
    int ndof = 0;
    bool cached = false; ///< rest quantities below are valid (no sliding coordinate involved)
    double c_len = 0, c_k1 = 0, c_k2 = 0, c_tw = 0;
    void add(int d) {
        for (int i = 0; i < ndof; ++i)
            if (dof[i] == d)
                return;
        assert(ndof < JET_MAX);
        dof[ndof++] = d;
    }
};

RodNetwork::RodNetwork(const design::StrandGraph& graph, const Section& section,
                       const ModelOptions& options)
    : m_graph(graph), m_section(section), m_options(options) {
    m_curves.reserve(graph.strands.size());
    for (const auto& s : graph.strands)
        m_curves.emplace_back(s, options.fillet_mm > 0 ? options.fillet_mm : section.width_mm);
}

RodNetwork::~RodNetwork() = default;

int RodNetwork::add_node(const Node& n) {
    m_nodes.push_back(n);
    return static_cast<int>(m_nodes.size()) - 1;
}
int RodNetwork::add_joint(int node, int crossing) {
    Joint j;
    j.node = node;
    j.crossing = crossing;
    m_joints.push_back(j);
    m_nodes[node].joint = static_cast<int>(m_joints.size()) - 1;
    return m_nodes[node].joint;
}
int RodNetwork::add_slide(const Slide& s) {
    m_slides.push_back(s);
    return static_cast<int>(m_slides.size()) - 1;
}
int RodNetwork::add_rod(Rod rod) {
    rod.first_edge = static_cast<int>(m_edges.size());
    int r = static_cast<int>(m_rods.size());
    for (int k = 0; k + 1 < static_cast<int>(rod.v.size()); ++k)
        m_edges.push_back({r, k});
    if (rod.fused_vertex.size() != rod.v.size())
        rod.fused_vertex.assign(rod.v.size(), -1);
    m_rods.push_back(std::move(rod));
    return r;
}
void RodNetwork::enable_macro(const PeriodicCell& cell) {
    m_cell = cell;
    m_macro_enabled = true;
}
void RodNetwork::set_macro_direction(double theta_rad) {
    m_macro_theta = theta_rad;
}

// ---- state access ----

namespace {

// Material coordinate of a vertex with T-typed slides.
template <class T, class Get> T material(const RodVertex& v, Get&& get, int slide0) {
    T m = T(v.s);
    if (v.slide_a >= 0)
        m = m + (1.0 - v.lambda) * get(slide0 + v.slide_a);
    if (v.slide_b >= 0)
        m = m + v.lambda * get(slide0 + v.slide_b);
    return m;
}

template <class T> V3<T> normalized(const V3<T>& a) {
    return scaled(1.0 / norm(a), a);
}

} // namespace

template <class T, class Get>
void RodNetwork::rest_state(const Stencil& st, Get&& get, T& len, T& k1, T& k2, T& tw) const {
    const Rod& rod = m_rods[st.rod];
    const V3<double> Z{0, 0, 1};
    auto rest_point = [&](const RodVertex& v) {
        return m_curves[rod.strand].at(material<T>(v, get, m_slide0));
    };
    // Rest frame (tangent, m1 = z) and rest length of rod edge k.
    auto rest_edge = [&](int k, Frame<T>& f, T& l) {
        V3<T> re = rest_point(rod.v[k + 1]) - rest_point(rod.v[k]);
        l = norm(re);
        f = {scaled(1.0 / l, re), lift<T>(Z)};
    };
    k1 = k2 = tw = T(0.0);
    switch (st.term) {
    case Term::Stretch:
        len = norm(rest_point(rod.v[st.k + 1]) - rest_point(rod.v[st.k]));
        break;
    case Term::Bend: {
        int n = static_cast<int>(rod.v.size()) - 1;
        Frame<T> a0, b0;
        T la, lb;
        rest_edge(st.k == 0 ? n - 1 : st.k - 1, a0, la);
        rest_edge(st.k, b0, lb);
        len = 0.5 * (la + lb);
        bend_twist_measures(a0, b0, k1, k2, tw);
        break;
    }
    case Term::Joint: {
        Frame<T> e0;
        T le;
        rest_edge(st.k, e0, le);
        Frame<T> f0{lift<T>(V3<double>{st.t_rest[0], st.t_rest[1], st.t_rest[2]}), lift<T>(Z)};
        len = 0.5 * le;
        if (st.arriving)
            bend_twist_measures(e0, f0, k1, k2, tw);
        else
            bend_twist_measures(f0, e0, k1, k2, tw);
        break;
    }
    default:
        len = T(1.0);
        break;
    }
}

// The planar kernels: the same energies for a planar state (z = 0, no twist, joint frames
// turned about z, reference d1 = z), where kappa1 = 0, the twist is 0 and kappa2 = -kappa with
// kappa = 2 (ta x tb)_z / (1 + ta . tb).
template <class T, class Get> T RodNetwork::planar_energy(const Stencil& st, Get&& get) const {
    const double E = m_section.youngs_modulus_mpa;
    const double EA = m_section.ea(), EI = E * m_section.i_in_plane();
    const Rod& rod = m_rods[st.rod];
    struct P2 {
        T x, y;
    };
    auto pos = [&](const RodVertex& v) {
        int d = 3 * v.node;
        P2 p{get(d) + v.shift.x, get(d + 1) + v.shift.y};
        if (m_macro0 >= 0 && (v.shift.x != 0 || v.shift.y != 0)) {
            double c = std::cos(m_macro_theta), sn = std::sin(m_macro_theta);
            double sd = c * v.shift.x + sn * v.shift.y, snn = -sn * v.shift.x + c * v.shift.y;
            T h0 = get(m_macro0), h1 = get(m_macro0 + 1), h2 = get(m_macro0 + 2);
            T a = h0 * sd + h2 * snn, b = h1 * snn + h2 * sd;
            p.x = p.x + a * c - b * sn;
            p.y = p.y + a * sn + b * c;
        }
        return p;
    };
    auto tangent = [&](int k, T& l) {
        P2 a = pos(rod.v[k]), b = pos(rod.v[k + 1]);
        T dx = b.x - a.x, dy = b.y - a.y;
        using std::sqrt;
        l = sqrt(dx * dx + dy * dy);
        return P2{dx / l, dy / l};
    };
    auto kappa = [](const P2& a, const P2& b) { return planar_curvature(a.x, a.y, b.x, b.y); };
    // Rest state (k20 = -kappa at rest): cached where nothing slides, else from the rest curve
    // at the material coordinates, in 2D.
    T len, k20;
    if (st.cached) {
        len = T(st.c_len);
        k20 = T(st.c_k2);
    } else {
        auto rest_tangent = [&](int k, T& l) {
            V3<T> a = m_curves[rod.strand].at(material<T>(rod.v[k], get, m_slide0));
            V3<T> b = m_curves[rod.strand].at(material<T>(rod.v[k + 1], get, m_slide0));
            T dx = b.x - a.x, dy = b.y - a.y;
            using std::sqrt;
            l = sqrt(dx * dx + dy * dy);
            return P2{dx / l, dy / l};
        };
        k20 = T(0.0);
        if (st.term == Term::Stretch) {
            rest_tangent(st.k, len);
        } else if (st.term == Term::Bend) {
            int n = static_cast<int>(rod.v.size()) - 1;
            T la, lb;
            P2 ta = rest_tangent(st.k == 0 ? n - 1 : st.k - 1, la), tb = rest_tangent(st.k, lb);
            len = 0.5 * (la + lb);
            k20 = -kappa(ta, tb);
        } else {
            T le;
            P2 te = rest_tangent(st.k, le);
            P2 tr{T(st.t_rest[0]), T(st.t_rest[1])};
            len = 0.5 * le;
            k20 = -(st.arriving ? kappa(te, tr) : kappa(tr, te));
        }
    }
    switch (st.term) {
    case Term::Stretch: {
        T l;
        tangent(st.k, l);
        return stretch_energy(l, len, EA);
    }
    case Term::Bend: {
        int n = static_cast<int>(rod.v.size()) - 1;
        T la, lb;
        P2 ta = tangent(st.k == 0 ? n - 1 : st.k - 1, la), tb = tangent(st.k, lb);
        return planar_bend_energy(kappa(ta, tb), -k20, len, EI);
    }
    case Term::Joint: {
        T le;
        P2 te = tangent(st.k, le);
        const auto& R = m_joints[st.joint].rotation;
        double rx = R[0] * st.t_rest[0] + R[1] * st.t_rest[1];
        double ry = R[3] * st.t_rest[0] + R[4] * st.t_rest[1];
        T phi = get(m_joint0 + 3 * st.joint + 2);
        using std::cos;
        using std::sin;
        T c = cos(phi), sn = sin(phi);
        P2 tj{c * rx - sn * ry, sn * rx + c * ry};
        return planar_bend_energy(st.arriving ? kappa(te, tj) : kappa(tj, te), -k20, len, EI);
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

template <class T, class Get> T RodNetwork::stencil_energy(const Stencil& st, Get&& get) const {
    if (m_planar_now &&
        (st.term == Term::Stretch || st.term == Term::Bend || st.term == Term::Joint))
        return planar_energy<T>(st, get);
    const double E = m_section.youngs_modulus_mpa;
    const double EA = m_section.ea();
    const double EI_in = E * m_section.i_in_plane(), EI_out = E * m_section.i_out_of_plane();
    const double GJ = E / (2 * (1 + m_section.poisson)) * m_section.torsion_j();

    auto macro_apply = [&](const Vec2& s, V3<T>& p) {
        if (m_macro0 < 0 || (s.x == 0 && s.y == 0))
            return;
        double c = std::cos(m_macro_theta), sn = std::sin(m_macro_theta);
        double dn_d = c * s.x + sn * s.y, dn_n = -sn * s.x + c * s.y; // d.s, n.s
        T h0 = get(m_macro0), h1 = get(m_macro0 + 1), h2 = get(m_macro0 + 2);
        T a = h0 * dn_d + h2 * dn_n; // coefficient of d
        T b = h1 * dn_n + h2 * dn_d; // coefficient of n
        p.x = p.x + a * c - b * sn;
        p.y = p.y + a * sn + b * c;
    };
    auto pos = [&](const RodVertex& v) {
        int d = 3 * v.node;
        V3<T> p{get(d) + v.shift.x, get(d + 1) + v.shift.y, get(d + 2)};
        macro_apply(v.shift, p);
        return p;
    };
    const Rod* rod = st.rod >= 0 ? &m_rods[st.rod] : nullptr;
    // Current material frame of rod edge k.
    auto edge_frame = [&](int k) {
        int e = rod->first_edge + k;
        return material_frame(pos(rod->v[k]), pos(rod->v[k + 1]),
                              V3<double>{m_ref_t[e][0], m_ref_t[e][1], m_ref_t[e][2]},
                              V3<double>{m_ref_d1[e][0], m_ref_d1[e][1], m_ref_d1[e][2]},
                              get(m_twist0 + e));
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
            rest_state<T>(st, get, len, k10, k20, tw0);
        }
    }
    const RodStiffness stiff{EI_out, EI_in, GJ};
    auto bend_energy = [&](const Frame<T>& a, const Frame<T>& b) {
        return bend_twist_energy(a, b, k10, k20, tw0, len, stiff);
    };

    switch (st.term) {
    case Term::Stretch:
        return stretch_energy(norm(pos(rod->v[st.k + 1]) - pos(rod->v[st.k])), len, EA);
    case Term::Bend: {
        int n = static_cast<int>(rod->v.size()) - 1; // edges
        return bend_energy(edge_frame(st.k == 0 ? n - 1 : st.k - 1), edge_frame(st.k));
    }
    case Term::Joint: {
        Frame<T> e = edge_frame(st.k);
        const auto& R = m_joints[st.joint].rotation;
        auto rot = [&](const std::array<double, 3>& v) {
            return V3<double>{R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
                              R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
                              R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
        };
        int jd = m_joint0 + 3 * st.joint;
        V3<T> w{get(jd), get(jd + 1), get(jd + 2)};
        Frame<T> f{rotate_by(w, rot(st.t_rest)), rotate_by(w, rot({0, 0, 1}))};
        return st.arriving ? bend_energy(e, f) : bend_energy(f, e);
    }
    case Term::SlideLimit: {
        T ma = T(st.s_a), mb = T(st.s_b);
        if (st.slide_a >= 0)
            ma = ma + get(m_slide0 + st.slide_a);
        if (st.slide_b >= 0)
            mb = mb + get(m_slide0 + st.slide_b);
        double g = std::min(m_options.sliding_gap_mm, 0.5 * (st.s_b - st.s_a));
        return sliding_limit_energy(mb - ma, g, EA);
    }
    case Term::Regularizer: {
        return sliding_regularizer_energy(get(m_slide0 + st.slide_a),
                                          m_options.sliding_regularizer_n_per_mm);
    }
    case Term::External:
    case Term::COUNT:
        break;
    }
    return T(0.0);
}

void RodNetwork::gather(Stencil& st) const {
    st.ndof = 0;
    auto vert = [&](const RodVertex& v) {
        st.add(3 * v.node);
        st.add(3 * v.node + 1);
        st.add(3 * v.node + 2);
        if (v.slide_a >= 0)
            st.add(m_slide0 + v.slide_a);
        if (v.slide_b >= 0)
            st.add(m_slide0 + v.slide_b);
        if (m_macro0 >= 0 && (v.shift.x != 0 || v.shift.y != 0))
            for (int i = 0; i < 3; ++i)
                st.add(m_macro0 + i);
    };
    auto edge = [&](int k) {
        const Rod& r = m_rods[st.rod];
        vert(r.v[k]);
        vert(r.v[k + 1]);
        st.add(m_twist0 + r.first_edge + k);
    };
    switch (st.term) {
    case Term::Stretch: {
        const Rod& r = m_rods[st.rod];
        vert(r.v[st.k]);
        vert(r.v[st.k + 1]);
        break;
    }
    case Term::Bend: {
        const Rod& r = m_rods[st.rod];
        int n = static_cast<int>(r.v.size()) - 1;
        edge(st.k == 0 ? n - 1 : st.k - 1);
        edge(st.k);
        break;
    }
    case Term::Joint:
        edge(st.k);
        for (int i = 0; i < 3; ++i)
            st.add(m_joint0 + 3 * st.joint + i);
        break;
    case Term::SlideLimit:
        if (st.slide_a >= 0)
            st.add(m_slide0 + st.slide_a);
        if (st.slide_b >= 0)
            st.add(m_slide0 + st.slide_b);
        break;
    case Term::Regularizer:
        st.add(m_slide0 + st.slide_a);
        break;
    default:
        break;
    }
}

void RodNetwork::finalize() {
    int nn = static_cast<int>(m_nodes.size());
    m_twist0 = 3 * nn;
    m_joint0 = m_twist0 + static_cast<int>(m_edges.size());
    m_slide0 = m_joint0 + 3 * static_cast<int>(m_joints.size());
    int total = m_slide0 + static_cast<int>(m_slides.size());
    m_macro0 = -1;
    if (m_macro_enabled) {
        m_macro0 = total;
        total += 3;
    }
    m_kind.assign(total, DofKind::X);
    m_q.assign(total, 0.0);
    m_load.assign(total, 0.0);
    for (int i = 0; i < nn; ++i) {
        m_kind[3 * i] = DofKind::X;
        m_kind[3 * i + 1] = DofKind::Y;
        m_kind[3 * i + 2] = DofKind::Z;
        m_q[3 * i] = m_nodes[i].rest.x;
        m_q[3 * i + 1] = m_nodes[i].rest.y;
        m_q[3 * i + 2] = m_nodes[i].rest.z;
    }
    for (int e = m_twist0; e < m_joint0; ++e)
        m_kind[e] = DofKind::Twist;
    for (int j = 0; j < static_cast<int>(m_joints.size()); ++j) {
        m_kind[m_joint0 + 3 * j] = DofKind::JointX;
        m_kind[m_joint0 + 3 * j + 1] = DofKind::JointY;
        m_kind[m_joint0 + 3 * j + 2] = DofKind::JointZ;
    }
    for (int s = m_slide0; s < m_slide0 + static_cast<int>(m_slides.size()); ++s)
        m_kind[s] = DofKind::Slide;
    if (m_macro0 >= 0)
        for (int i = 0; i < 3; ++i)
            m_kind[m_macro0 + i] = DofKind::Macro;

    m_roundoff = -1; // computed with the free set (update_roundoff)

    // Reference frames: rest tangents, d1 = z.
    m_ref_t.assign(m_edges.size(), {1, 0, 0});
    m_ref_d1.assign(m_edges.size(), {0, 0, 1});
    for (std::size_t e = 0; e < m_edges.size(); ++e) {
        const Rod& r = m_rods[m_edges[e].rod];
        Vec3 a = vertex_position(r.v[m_edges[e].k]), b = vertex_position(r.v[m_edges[e].k + 1]);
        double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z,
               l = std::sqrt(dx * dx + dy * dy + dz * dz);
        m_ref_t[e] = {dx / l, dy / l, dz / l};
    }

    // Stencils.
    m_stencils.clear();
    for (int r = 0; r < static_cast<int>(m_rods.size()); ++r) {
        const Rod& rod = m_rods[r];
        int n = static_cast<int>(rod.v.size()) - 1;
        for (int k = 0; k < n; ++k) {
            Stencil st;
            st.term = Term::Stretch;
            st.rod = r;
            st.k = k;
            m_stencils.push_back(st);
        }
        const RestCurve& curve = m_curves[rod.strand];
        for (int k = rod.closed ? 0 : 1; k < n; ++k) {
            int joint = rod.fused_vertex[k];
            if (joint < 0) {
                Stencil st;
                st.term = Term::Bend;
                st.rod = r;
                st.k = k;
                m_stencils.push_back(st);
                continue;
            }
            // Fused: both adjacent edges couple to the joint frame.
            double s = rod.v[k].s, h = 1e-4;
            V3<double> t = curve.at(s + h) - curve.at(s - h);
            double l = norm(t);
            Stencil arr, lea;
            arr.term = lea.term = Term::Joint;
            arr.rod = lea.rod = r;
            arr.joint = lea.joint = joint;
            arr.t_rest = lea.t_rest = {t.x / l, t.y / l, 0};
            arr.arriving = true;
            arr.k = k == 0 ? n - 1 : k - 1;
            lea.k = k;
            m_stencils.push_back(arr);
            m_stencils.push_back(lea);
        }
        // Open rods fused at their first/last vertex (a crossing at a strand end) couple too.
        if (!rod.closed)
            for (int k : {0, n})
                if (rod.fused_vertex[k] >= 0) {
                    double s = rod.v[k].s, h = 1e-4;
                    V3<double> t = curve.at(s + h) - curve.at(s - h);
                    double l = norm(t);
                    Stencil st;
                    st.term = Term::Joint;
                    st.rod = r;
                    st.joint = rod.fused_vertex[k];
                    st.t_rest = {t.x / l, t.y / l, 0};
                    st.arriving = k == n;
                    st.k = k == n ? n - 1 : 0;
                    m_stencils.push_back(st);
                }
        // Sliding limits between consecutive anchors (crossings and strand ends) where one
        // slides and the other is fixed to this strand.
        struct Anchor {
            double s;
            int slide;
        };
        std::vector<Anchor> anchors;
        for (int k = 0; k <= n; ++k) {
            const RodVertex& v = rod.v[k];
            const Node& nd = m_nodes[v.node];
            bool anchor = v.lambda == 0 && (nd.crossing >= 0 || nd.strand_end);
            if (anchor)
                anchors.push_back({v.s, v.slide_b < 0 ? v.slide_a : -1});
        }
        // Sharp corners of a polyline strand cannot pass through a (straight) channel either.
        const design::Strand& strand = m_graph.strands[rod.strand];
        if (!strand.spline && !anchors.empty()) {
            double s0 = rod.v.front().s, s1 = rod.v.back().s;
            for (double corner : strand.sharp_corners(SHARP_CORNER_DEG)) {
                for (double wrap : {-strand.length, 0.0, strand.length, 2 * strand.length}) {
                    double sc = corner + wrap;
                    if ((strand.closed || wrap == 0) && sc > s0 && sc < s1)
                        anchors.push_back({sc, -1});
                }
            }
            std::sort(anchors.begin(), anchors.end(),
                      [](const auto& a, const auto& b) { return a.s < b.s; });
        }
        for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
            // A channel cannot pass a feature fixed on the sliding strand (a fused crossing,
            // a channel it carries, a sharp corner, its end); two sliding crossings keep their
            // order anyway.
            if ((anchors[i].slide < 0) == (anchors[i + 1].slide < 0))
                continue;
            Stencil st;
            st.term = Term::SlideLimit;
            st.slide_a = anchors[i].slide;
            st.slide_b = anchors[i + 1].slide;
            st.s_a = anchors[i].s;
            st.s_b = anchors[i + 1].s;
            m_stencils.push_back(st);
        }
    }
    for (int s = 0; s < static_cast<int>(m_slides.size()); ++s) {
        Stencil st;
        st.term = Term::Regularizer;
        st.slide_a = s;
        m_stencils.push_back(st);
    }
    for (auto& st : m_stencils) {
        gather(st);
        // Rest quantities are constants where nothing slides: evaluate them once.
        if (st.term == Term::Stretch || st.term == Term::Bend || st.term == Term::Joint) {
            bool slides = false;
            for (int i = 0; i < st.ndof; ++i)
                slides = slides || m_kind[st.dof[i]] == DofKind::Slide;
            if (!slides) {
                auto get = [&](int d) { return m_q[d]; };
                rest_state<double>(st, get, st.c_len, st.c_k1, st.c_k2, st.c_tw);
                st.cached = true;
            }
        }
    }
    set_free(std::vector<char>(m_q.size(), 1));
}

Vec3 RodNetwork::vertex_position(const RodVertex& v) const {
    return vertex_position(v, m_q);
}
Vec3 RodNetwork::vertex_position(const RodVertex& v, const std::vector<double>& q) const {
    Vec3 p{q[3 * v.node] + v.shift.x, q[3 * v.node + 1] + v.shift.y, q[3 * v.node + 2]};
    if (m_macro0 >= 0 && (v.shift.x != 0 || v.shift.y != 0)) {
        double c = std::cos(m_macro_theta), sn = std::sin(m_macro_theta);
        double sd = c * v.shift.x + sn * v.shift.y, sn_ = -sn * v.shift.x + c * v.shift.y;
        double h0 = q[m_macro0], h1 = q[m_macro0 + 1], h2 = q[m_macro0 + 2];
        double a = h0 * sd + h2 * sn_, b = h1 * sn_ + h2 * sd;
        p.x += a * c - b * sn;
        p.y += a * sn + b * c;
    }
    return p;
}
Vec3 RodNetwork::vertex_rest_position(const Rod& rod, const RodVertex& v) const {
    auto get = [&](int d) { return m_q[d]; };
    V3<double> p = m_curves[rod.strand].at(material<double>(v, get, m_slide0));
    return {p.x, p.y, p.z};
}

Vec3 RodNetwork::rest_point(int strand, double s) const {
    V3<double> p = m_curves[strand].at(s);
    return {p.x, p.y, 0};
}

void RodNetwork::refine_crossing(int a, int b, double& s0, double& s1) const {
    for (int it = 0; it < 20; ++it) {
        const double h = 1e-6;
        V3<double> pa = m_curves[a].at(s0), pb = m_curves[b].at(s1);
        V3<double> ta = scaled(1 / (2 * h), m_curves[a].at(s0 + h) - m_curves[a].at(s0 - h));
        V3<double> tb = scaled(1 / (2 * h), m_curves[b].at(s1 + h) - m_curves[b].at(s1 - h));
        // pa + ta d0 = pb + tb d1
        double rx = pb.x - pa.x, ry = pb.y - pa.y;
        double det = ta.x * (-tb.y) - (-tb.x) * ta.y;
        if (std::abs(det) < 1e-12)
            return;
        double d0 = (rx * (-tb.y) - (-tb.x) * ry) / det;
        double d1 = (ta.x * ry - ta.y * rx) / det;
        s0 += d0;
        s1 += d1;
        if (std::abs(d0) + std::abs(d1) < 1e-13)
            return;
    }
}

// ---- evaluation ----

double RodNetwork::evaluate(const std::vector<double>& q, unsigned mask,
                            std::array<double, TERM_COUNT>* by_term) const {
    auto get = [&](int d) { return q[d]; };
    m_planar_now = planar_state(q);
    std::array<double, TERM_COUNT> sum{};
    for (const auto& st : m_stencils)
        if (mask & (1u << static_cast<int>(st.term)))
            sum[static_cast<int>(st.term)] += stencil_energy<double>(st, get);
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
    Jet<N> r = stencil_energy<Jet<N>>(st, get);
    // The lower triangle's first nseed rows are its first nseed (nseed + 1) / 2 entries.
    sink(nseed, seeded, r.g, r.h);
}

// Evaluates one stencil's gradient and Hessian in its free DoFs (all DoFs when to_free is
// null) with the smallest jet that holds them; sink(n, dofs, grad, lower-triangle Hessian).
template <class Sink>
void RodNetwork::stencil_derivatives(const Stencil& st, const std::vector<double>& q,
                                     const std::vector<int>* to_free, Sink&& sink) const {
    std::array<int, JET_MAX> local{}, seeded{};
    int nseed = 0;
    for (int i = 0; i < st.ndof; ++i) {
        bool is_free = !to_free || (*to_free)[st.dof[i]] >= 0;
        local[i] = is_free ? nseed : -1;
        if (is_free)
            seeded[nseed++] = st.dof[i];
    }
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

void RodNetwork::update_frames() {
    for (std::size_t e = 0; e < m_edges.size(); ++e) {
        const Rod& r = m_rods[m_edges[e].rod];
        Vec3 a = vertex_position(r.v[m_edges[e].k]), b = vertex_position(r.v[m_edges[e].k + 1]);
        V3<double> t{b.x - a.x, b.y - a.y, b.z - a.z};
        t = scaled(1.0 / norm(t), t);
        V3<double> told{m_ref_t[e][0], m_ref_t[e][1], m_ref_t[e][2]};
        V3<double> d{m_ref_d1[e][0], m_ref_d1[e][1], m_ref_d1[e][2]};
        if (1 + dot(told, t) > 1e-9)
            d = transport(d, told, t);
        d = d - scaled(dot(d, t), t);
        d = scaled(1.0 / norm(d), d);
        m_ref_t[e] = {t.x, t.y, t.z};
        m_ref_d1[e] = {d.x, d.y, d.z};
    }
    for (std::size_t j = 0; j < m_joints.size(); ++j) {
        int jd = m_joint0 + 3 * static_cast<int>(j);
        V3<double> w{m_q[jd], m_q[jd + 1], m_q[jd + 2]};
        if (dot(w, w) == 0)
            continue;
        auto& R = m_joints[j].rotation;
        std::array<double, 9> out{};
        for (int c = 0; c < 3; ++c) { // rotate each column
            V3<double> col{R[c], R[3 + c], R[6 + c]};
            V3<double> rc = rotate_by(w, col);
            out[c] = rc.x;
            out[3 + c] = rc.y;
            out[6 + c] = rc.z;
        }
        R = out;
        m_q[jd] = m_q[jd + 1] = m_q[jd + 2] = 0;
    }
}

// ---- free DoFs and the sparse pattern ----

// Round-off of the forces: positions of magnitude X carry an absolute error of eps X, so an
// edge of length l has a strain error eps X / l and a stretching force error EA eps X / l.
// Bending: the turning angle carries eps X / l, the curvature eps X / l^2, the moment
// EI eps X / l^2 and the force at the vertex EI eps X / l^3. Over the edges that move (an edge
// whose nodes are both held, such as a clamp's short inner edge, adds nothing).
void RodNetwork::update_roundoff() {
    double extent = 1, shortest = 1e300;
    for (const Node& nd : m_nodes)
        extent = std::max({extent, std::abs(nd.rest.x), std::abs(nd.rest.y), std::abs(nd.rest.z)});
    auto moves = [&](int node) {
        if (m_free.empty())
            return true;
        for (int c = 0; c < 3; ++c)
            if (m_free[3 * node + c])
                return true;
        return false;
    };
    for (const Rod& r : m_rods)
        for (std::size_t k = 0; k + 1 < r.v.size(); ++k) {
            if (!moves(r.v[k].node) && !moves(r.v[k + 1].node))
                continue;
            Vec3 a = vertex_position(r.v[k]), b = vertex_position(r.v[k + 1]);
            double l = std::sqrt((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y) +
                                 (b.z - a.z) * (b.z - a.z));
            if (l > 0)
                shortest = std::min(shortest, l);
        }
    if (shortest > 1e299)
        shortest = m_options.max_edge_mm;
    const double ei =
        m_section.youngs_modulus_mpa * std::max(m_section.i_in_plane(), m_section.i_out_of_plane());
    m_roundoff =
        2.2e-16 * extent * (m_section.ea() / shortest + ei / (shortest * shortest * shortest));
}

void RodNetwork::set_free(const std::vector<char>& free) {
    if (free == m_free && !m_free_index.empty())
        return; // same free set: keep the pattern
    m_free = free;
    m_free_index.clear();
    m_full_to_free.assign(m_q.size(), -1);
    for (std::size_t i = 0; i < m_q.size(); ++i)
        if (m_free[i]) {
            m_full_to_free[i] = static_cast<int>(m_free_index.size());
            m_free_index.push_back(static_cast<int>(i));
        }
    m_pattern_dirty = true;
    update_roundoff();
}

const SparsePattern& RodNetwork::pattern() const {
    if (m_pattern_dirty)
        build_pattern();
    return m_pattern;
}

void RodNetwork::build_pattern() const {
    m_pattern_dirty = false;
    std::size_t n = m_free_index.size();
    std::vector<std::vector<int>> cols(n);
    for (const auto& st : m_stencils)
        for (int a = 0; a < st.ndof; ++a) {
            int fa = m_full_to_free[st.dof[a]];
            if (fa < 0)
                continue;
            for (int b = 0; b < st.ndof; ++b) {
                int fb = m_full_to_free[st.dof[b]];
                if (fb >= 0 && fb <= fa)
                    cols[fa].push_back(fb);
            }
        }
    m_pattern.n = n;
    m_pattern.col_start.assign(n + 1, 0);
    m_pattern.row.clear();
    for (std::size_t c = 0; c < n; ++c) {
        auto& v = cols[c];
        v.push_back(static_cast<int>(c)); // always a diagonal entry
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
        m_pattern.row.insert(m_pattern.row.end(), v.begin(), v.end());
        m_pattern.col_start[c + 1] = static_cast<int>(m_pattern.row.size());
    }
    auto slot = [&](int r, int c) {
        auto b = m_pattern.row.begin() + m_pattern.col_start[c];
        auto e = m_pattern.row.begin() + m_pattern.col_start[c + 1];
        return static_cast<int>(std::lower_bound(b, e, r) - m_pattern.row.begin());
    };
    m_slots.assign(m_stencils.size(), {});
    for (std::size_t s = 0; s < m_stencils.size(); ++s) {
        const auto& st = m_stencils[s];
        std::vector<int> fr;
        for (int a = 0; a < st.ndof; ++a)
            if (m_full_to_free[st.dof[a]] >= 0)
                fr.push_back(m_full_to_free[st.dof[a]]);
        auto& sl = m_slots[s];
        for (std::size_t i = 0; i < fr.size(); ++i)
            for (std::size_t j = 0; j <= i; ++j)
                sl.push_back(slot(std::min(fr[i], fr[j]), std::max(fr[i], fr[j])));
    }
}

void RodNetwork::get(std::vector<double>& x) const {
    x.resize(m_free_index.size());
    for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = m_q[m_free_index[i]];
}
void RodNetwork::set(const std::vector<double>& x) {
    for (std::size_t i = 0; i < x.size(); ++i)
        m_q[m_free_index[i]] = x[i];
}
double RodNetwork::value() const {
    return evaluate(m_q, ~0u, nullptr);
}
double RodNetwork::value_at(const std::vector<double>& x) {
    std::vector<double> q = m_q;
    for (std::size_t i = 0; i < x.size(); ++i)
        q[m_free_index[i]] = x[i];
    return evaluate(q, ~0u, nullptr);
}

void RodNetwork::derivatives(std::vector<double>& grad, std::vector<double>& hess) {
    if (m_pattern_dirty)
        build_pattern();
    m_planar_now = planar_state(m_q);
    const std::size_t ns = m_stencils.size(), nf = m_free_index.size(), nnz = m_pattern.row.size();
    auto assemble = [&](std::size_t begin, std::size_t end, double* g, double* h) {
        for (std::size_t s = begin; s < end; ++s) {
            const auto& sl = m_slots[s];
            stencil_derivatives(m_stencils[s], m_q, &m_full_to_free,
                                [&](int n, const auto& seeded, const double* sg, const double* sh) {
                                    for (int i = 0; i < n; ++i)
                                        g[m_full_to_free[seeded[i]]] += sg[i];
                                    for (int k = 0, e = n * (n + 1) / 2; k < e; ++k)
                                        h[sl[k]] += sh[k];
                                });
        }
    };
    grad.assign(nf, 0.0);
    hess.assign(nnz, 0.0);
    int threads =
        m_options.threads > 0
            ? m_options.threads
            : static_cast<int>(std::min(4u, std::max(1u, std::thread::hardware_concurrency())));
    if (threads <= 1 || ns < 4000) {
        assemble(0, ns, grad.data(), hess.data());
    } else {
        // Stencils split in contiguous chunks, each thread into its own buffers, then summed.
        std::vector<std::vector<double>> g(threads - 1, std::vector<double>(nf, 0.0));
        std::vector<std::vector<double>> h(threads - 1, std::vector<double>(nnz, 0.0));
        std::vector<std::thread> pool;
        for (int t = 1; t < threads; ++t)
            pool.emplace_back([&, t] {
                assemble(ns * t / threads, ns * (t + 1) / threads, g[t - 1].data(),
                         h[t - 1].data());
            });
        assemble(0, ns / threads, grad.data(), hess.data());
        for (auto& th : pool)
            th.join();
        for (int t = 0; t + 1 < threads; ++t) {
            for (std::size_t i = 0; i < nf; ++i)
                grad[i] += g[t][i];
            for (std::size_t k = 0; k < nnz; ++k)
                hess[k] += h[t][k];
        }
    }
    for (std::size_t i = 0; i < nf; ++i)
        grad[i] -= m_load[m_free_index[i]];
}

void RodNetwork::scale(std::vector<double>& d) const {
    // Lumped stiffness per DoF kind: positions EA / edge, angles EI / edge, slides EA / edge,
    // macro strain EA x cell size.
    double h = m_options.max_edge_mm;
    double EA = m_section.ea(), EI = m_section.youngs_modulus_mpa * m_section.i_in_plane();
    d.resize(m_free_index.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
        switch (m_kind[m_free_index[i]]) {
        case DofKind::X:
        case DofKind::Y:
        case DofKind::Z:
        case DofKind::Slide:
            d[i] = EA / h;
            break;
        case DofKind::Twist:
        case DofKind::JointX:
        case DofKind::JointY:
        case DofKind::JointZ:
            d[i] = EI / h;
            break;
        case DofKind::Macro:
            d[i] = EA * std::sqrt(m_cell.area());
            break;
        }
    }
}

double RodNetwork::residual(const std::vector<double>& g) const {
    double r = 0, h = m_options.max_edge_mm;
    for (std::size_t i = 0; i < g.size(); ++i) {
        DofKind k = m_kind[m_free_index[i]];
        double v = std::abs(g[i]);
        if (k == DofKind::Twist || k == DofKind::JointX || k == DofKind::JointY ||
            k == DofKind::JointZ)
            v /= h;
        else if (k == DofKind::Macro)
            v /= std::sqrt(m_cell.area());
        r = std::max(r, v);
    }
    return r;
}

void RodNetwork::perturb(double amplitude, unsigned seed) {
    // Out-of-plane offsets of the free nodes (a deterministic hash of the seed and index).
    for (std::size_t i = 0; i < m_free_index.size(); ++i) {
        int d = m_free_index[i];
        if (m_kind[d] != DofKind::Z)
            continue;
        unsigned h = seed * 2654435761u ^ static_cast<unsigned>(d) * 2246822519u;
        h ^= h >> 15;
        h *= 2654435761u;
        h ^= h >> 13;
        m_q[d] += amplitude * ((h & 0xffff) / 32767.5 - 1.0);
    }
}

} // namespace pdw::sim

// The rod network's DoF layout: stencils gathered from rods, joints and slides, the free-DoF
// map, round-off scales and the sparse pattern of the Hessian.
#include "sim/energies.hpp"
#include "sim/network.hpp"
#include "sim/network_stencil.hpp"
#include "sim/rest_curve.hpp"
#include "sim/rod_math.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <new>
#include <stdexcept>
#include <thread>

namespace pdw::sim {

using namespace network_detail;

double limit_gap(const ModelOptions& o, const std::vector<CrossingReach>* reach,
                 const design::StrandGraph& g, double width, int slide, bool forward,
                 LimitFeature feature, int fixed, int fixed_side) {
    if (!reach || o.uniform_sliding_gap)
        return o.sliding_gap_mm;
    // The channel's reach along its slider towards the feature, the feature's back towards it.
    const CrossingReach& rs = (*reach)[slide];
    const int ss = g.crossings[slide].slider;
    double gap = forward ? rs.fwd[ss] : rs.back[ss];
    switch (feature) {
    case LimitFeature::Crossing:
        gap += forward ? (*reach)[fixed].back[fixed_side] : (*reach)[fixed].fwd[fixed_side];
        break;
    case LimitFeature::Corner:
        gap += width / 2;
        break;
    case LimitFeature::StrandEnd:
        break;
    }
    return gap;
}

std::vector<double> RodNetwork::channel_stiffness(const Rod& rod,
                                                  const std::vector<CrossingReach>& reach) const {
    const int n = static_cast<int>(rod.v.size()) - 1;
    std::vector<double> f(static_cast<std::size_t>(std::max(n, 0)), 1.0);
    if (reach.empty() || m_options.channel_section == 1)
        return f;
    // The bases (between the feet) of the channels this strand carries, in its arc length.
    const design::Strand& strand = m_graph.strands[rod.strand];
    const double w = m_section.width_mm;
    std::vector<std::pair<double, double>> bases;
    for (auto [c, side] : m_graph.along[rod.strand]) {
        const auto& x = m_graph.crossings[c];
        if (x.type != design::ConnectionType::Sliding || x.slider == side)
            continue;
        const double s = x.s[side];
        bases.push_back({s - reach[c].back[side] + w / 2, s + reach[c].fwd[side] - w / 2});
    }
    for (int k = 0; k < n; ++k) {
        double m = 0.5 * (rod.v[k].s + rod.v[k + 1].s);
        for (auto [lo, hi] : bases)
            for (double wrap : {0.0, strand.length, -strand.length}) {
                if (wrap != 0 && !strand.closed)
                    continue;
                if (m + wrap > lo && m + wrap < hi)
                    f[static_cast<std::size_t>(k)] = m_options.channel_section;
            }
    }
    return f;
}

std::vector<RodNetwork::StencilShape> RodNetwork::stencil_shapes() const {
    std::vector<StencilShape> out;
    out.reserve(m_stencils.size());
    for (const Stencil& st : m_stencils) {
        StencilShape sh;
        sh.term = st.term;
        sh.stiff = st.stiff;
        sh.gap = st.term == Term::SlideLimit ? st.gap : 0;
        auto vertex = [&](const RodVertex& v) {
            const Vec3 p = vertex_position(v);
            std::array<double, 2> w{v.slide_a >= 0 ? 1 - v.lambda : 0,
                                    v.slide_b >= 0 ? v.lambda : 0};
            if (w[0] > w[1])
                std::swap(w[0], w[1]);
            sh.p[static_cast<std::size_t>(sh.n)] = {p.x, p.y};
            sh.weight[static_cast<std::size_t>(sh.n++)] = w;
        };
        if (st.term == Term::SlideLimit) {
            sh.extra = st.s_b - st.s_a;
            for (int k : st.limit_vtx)
                if (k >= 0)
                    vertex(m_rods[st.limit_rod].v[k]);
        } else if (st.term == Term::Regularizer) {
            const int d = 3 * m_slides[st.slide_a].node;
            sh.p[0] = {m_q[d], m_q[d + 1]};
            sh.n = 1;
        } else if (st.rod >= 0) {
            for (int i = 0; i < st.nv; ++i)
                vertex(m_rods[st.rod].v[st.vtx[i]]);
            if (st.nv == 4) { // a closed rod's bend at its closure: one vertex, two images
                sh.p[2] = sh.p[3] + (sh.p[1] - sh.p[2]);
                sh.weight[2] = sh.weight[3];
                sh.n = 3;
            }
        }
        out.push_back(sh);
    }
    return out;
}

void RodNetwork::gather(Stencil& st) const {
    st.ndof = 0;
    st.nv = 0;
    auto vert = [&](int k) {
        const RodVertex& v = m_rods[st.rod].v[k];
        st.vtx[st.nv++] = k;
        st.add(3 * v.node);
        st.add(3 * v.node + 1);
        st.add(3 * v.node + 2);
        if (v.slide_a >= 0)
            st.add(m_slide0 + v.slide_a);
        if (v.slide_b >= 0)
            st.add(m_slide0 + v.slide_b);
        if (macro_image(v))
            for (int i = 0; i < 3; ++i)
                st.add(m_macro0 + i);
    };
    auto twist = [&](int slot, int k) {
        st.edge[slot] = m_rods[st.rod].first_edge + k;
        st.add(m_twist0 + st.edge[slot]);
    };
    switch (st.term) {
    case Term::Stretch:
        vert(st.k);
        vert(st.k + 1);
        break;
    case Term::Bend: {
        const int n = static_cast<int>(m_rods[st.rod].v.size()) - 1;
        const int ka = st.k == 0 ? n - 1 : st.k - 1;
        vert(ka);
        vert(ka + 1);
        if (ka + 1 != st.k) // a closed rod's bend across its closure vertex: four vertices
            vert(st.k);
        vert(st.k + 1);
        twist(0, ka);
        twist(1, st.k);
        break;
    }
    case Term::Joint:
        vert(st.k);
        vert(st.k + 1);
        twist(0, st.k);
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

// A DoF's cell is that of the node instance it is read through: a rod vertex's shift for its
// position; for a closed rod's bend across its closure vertex, the vertices and the edge after
// it one closure shift on (the next period of the rod); a joint's, its fused vertex's; a
// sliding coordinate's, that of the slider's vertex at its crossing nearest along the rod.
// Twists are the rod's own (cell 0).
bool RodNetwork::dof_cells(const Stencil& st, std::array<std::array<int, 2>, JET_MAX>& cell) const {
    const bool periodic = cross(m_cell.a1, m_cell.a2) != 0;
    auto lattice = [&](Vec2 v) -> std::array<int, 2> {
        if (!periodic)
            return {0, 0};
        const Vec2 c = lattice_coordinates(v, m_cell.a1, m_cell.a2);
        return {static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y))};
    };
    std::array<bool, JET_MAX> set{};
    bool ok = true;
    auto put = [&](int dof, std::array<int, 2> c) {
        for (int i = 0; i < st.ndof; ++i)
            if (st.dof[i] == dof) {
                if (set[i] && cell[i] != c)
                    ok = false;
                cell[i] = c;
                set[i] = true;
                return;
            }
    };
    // The shift of slide `slide`'s crossing on `rod` as seen from its vertex k.
    auto slide_shift = [&](const Rod& rod, int k, int slide) {
        const int last = static_cast<int>(rod.v.size()) - 1;
        const int node = m_slides[slide].node;
        int best_d = 1 << 30;
        Vec2 out = rod.v[k].shift;
        for (int j = 0; j <= last; ++j) {
            if (rod.v[j].node != node || rod.v[j].lambda != 0)
                continue;
            for (int w = rod.closed ? -1 : 0; w <= (rod.closed ? 1 : 0); ++w) {
                const int d = std::abs(j + w * last - k);
                if (d < best_d) {
                    best_d = d;
                    out = rod.v[j].shift + static_cast<double>(w) * rod.closure_shift;
                }
            }
        }
        return out;
    };
    for (int i = 0; i < st.ndof; ++i)
        cell[i] = {0, 0};
    if (st.rod >= 0) {
        const Rod& rod = m_rods[st.rod];
        const bool wraps = st.term == Term::Bend && st.nv == 4;
        for (int i = 0; i < st.nv; ++i) {
            const int k = st.vtx[i];
            const RodVertex& v = rod.v[k];
            const Vec2 extra = wraps && i >= 2 ? rod.closure_shift : Vec2{};
            const auto c = lattice(v.shift + extra);
            for (int d = 0; d < 3; ++d)
                put(3 * v.node + d, c);
            for (int sl : {v.slide_a, v.slide_b})
                if (sl >= 0)
                    put(m_slide0 + sl, lattice(slide_shift(rod, k, sl) + extra));
        }
        for (int slot = 0; slot < 2; ++slot)
            if (st.edge[slot] >= 0)
                put(m_twist0 + st.edge[slot],
                    lattice(wraps && slot == 1 ? rod.closure_shift : Vec2{}));
        if (st.term == Term::Joint) {
            const auto c = lattice(rod.v[st.arriving ? st.k + 1 : st.k].shift);
            for (int d = 0; d < 3; ++d)
                put(m_joint0 + 3 * st.joint + d, c);
        }
    } else if (st.term == Term::SlideLimit && st.limit_rod >= 0) {
        const Rod& rod = m_rods[st.limit_rod];
        const int slides[2] = {st.slide_a, st.slide_b};
        for (int e = 0; e < 2; ++e)
            if (slides[e] >= 0 && st.limit_vtx[e] >= 0)
                put(m_slide0 + slides[e], lattice(rod.v[st.limit_vtx[e]].shift));
    }
    return ok;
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
    m_previous.built = false; // a layout's slots are per stencil
    m_pattern_dirty = true;
    const std::vector<CrossingReach> reach =
        m_options.feature_reach ? m_options.feature_reach(m_graph) : std::vector<CrossingReach>{};
    for (int r = 0; r < static_cast<int>(m_rods.size()); ++r) {
        const Rod& rod = m_rods[r];
        int n = static_cast<int>(rod.v.size()) - 1;
        const std::vector<double> stiff = channel_stiffness(rod, reach);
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
                st.stiff = 0.5 * (stiff[k == 0 ? n - 1 : k - 1] + stiff[k]);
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
            arr.stiff = stiff[arr.k];
            lea.stiff = stiff[lea.k];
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
                    st.stiff = stiff[st.k];
                    m_stencils.push_back(st);
                }
        // Sliding limits between consecutive anchors (crossings and strand ends) where one
        // slides and the other is fixed to this strand.
        struct Anchor {
            double s;
            int slide;
            LimitFeature feature;
            int crossing;
            int vertex = -1; ///< the rod vertex (-1: a corner)
        };
        std::vector<Anchor> anchors;
        for (int k = 0; k <= n; ++k) {
            const RodVertex& v = rod.v[k];
            const Node& nd = m_nodes[v.node];
            if (v.lambda != 0 || !(nd.crossing >= 0 || nd.strand_end))
                continue;
            anchors.push_back({v.s, v.slide_b < 0 ? v.slide_a : -1,
                               nd.crossing >= 0 ? LimitFeature::Crossing : LimitFeature::StrandEnd,
                               nd.crossing, k});
        }
        // Sharp corners of a polyline strand cannot pass through a (straight) channel either.
        const design::Strand& strand = m_graph.strands[rod.strand];
        if (!strand.spline && !anchors.empty()) {
            double s0 = rod.v.front().s, s1 = rod.v.back().s;
            for (double corner : strand.sharp_corners(SHARP_CORNER_DEG)) {
                for (double wrap : {-strand.length, 0.0, strand.length, 2 * strand.length}) {
                    double sc = corner + wrap;
                    if ((strand.closed || wrap == 0) && sc > s0 && sc < s1)
                        anchors.push_back({sc, -1, LimitFeature::Corner, -1, -1});
                }
            }
            std::sort(anchors.begin(), anchors.end(),
                      [](const auto& a, const auto& b) { return a.s < b.s; });
        }
        for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
            // A channel cannot pass a feature fixed on the sliding strand (a fused crossing,
            // a channel it carries, a sharp corner, its end), nor another channel it slides
            // through (both move: the material between them must not vanish).
            const Anchor &a = anchors[i], &b = anchors[i + 1];
            if (a.slide < 0 && b.slide < 0)
                continue;
            Stencil st;
            st.term = Term::SlideLimit;
            st.slide_a = a.slide;
            st.slide_b = b.slide;
            st.s_a = a.s;
            st.s_b = b.s;
            st.limit_rod = r;
            st.limit_vtx = {a.vertex, b.vertex};
            const Anchor &sliding = a.slide >= 0 ? a : b, &fixed = a.slide >= 0 ? b : a;
            // The slider's side at the other crossing: its own (another channel it passes),
            // the carrier of a channel there, else (a weld, the same reach both ways) the side
            // this strand is, when it is not an image.
            int fixed_side = 0;
            if (fixed.feature == LimitFeature::Crossing) {
                const auto& fc = m_graph.crossings[fixed.crossing];
                fixed_side = fixed.slide >= 0                             ? fc.slider
                             : fc.type == design::ConnectionType::Sliding ? 1 - fc.slider
                             : fc.strand[1] == rod.strand                 ? 1
                                                                          : 0;
            }
            const double gap = limit_gap(m_options, reach.empty() ? nullptr : &reach, m_graph,
                                         m_section.width_mm, m_slides[sliding.slide].crossing,
                                         a.slide >= 0, fixed.feature, fixed.crossing, fixed_side);
            // Never inside the penalty at rest.
            st.gap = std::min(gap, 0.5 * (b.s - a.s));
            // Where the slider is printed coming down to the bed between the two (a weld or a
            // channel it carries there), its ramp catches on the bottom strand sooner: the
            // channel may slide only the printed room towards it.
            if (m_options.bump_limits && !reach.empty() && !m_options.uniform_sliding_gap &&
                fixed.slide < 0) {
                const double room =
                    reach[m_slides[sliding.slide].crossing].slide_room[a.slide >= 0 ? 1 : 0];
                if (room < b.s - a.s)
                    st.gap = std::max(st.gap, b.s - a.s - room);
            }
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
            if (!slides)
                cache_rest_state(st);
        }
    }
    set_free(std::vector<char>(m_q.size(), 1));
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
    if (m_previous.built && free == m_previous.free) {
        // Back to the previous free set: swap the layouts.
        const bool current_built = !m_pattern_dirty && !m_free_index.empty();
        std::swap(m_free, m_previous.free);
        std::swap(m_free_index, m_previous.free_index);
        std::swap(m_full_to_free, m_previous.full_to_free);
        std::swap(m_pattern, m_previous.pattern);
        std::swap(m_slots, m_previous.slots);
        m_previous.built = current_built;
        m_pattern_dirty = false;
        update_roundoff();
        return;
    }
    // Keep the current layout for a switch back.
    m_previous.built = !m_pattern_dirty && !m_free_index.empty();
    if (m_previous.built) {
        m_previous.free = std::move(m_free);
        m_previous.free_index = std::move(m_free_index);
        m_previous.full_to_free = std::move(m_full_to_free);
        m_previous.pattern = std::move(m_pattern);
        m_previous.slots = std::move(m_slots);
    }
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
    // A stencil's free DoFs (seed_dofs, the assembly's) as free indices into fr; how many.
    auto free_indices = [&](const Stencil& st, int* fr) {
        std::array<int, JET_MAX> local{}, seeded{};
        const int nf = seed_dofs(st, &m_full_to_free, local, seeded);
        for (int i = 0; i < nf; ++i)
            fr[i] = m_full_to_free[seeded[i]];
        return nf;
    };
    std::vector<std::vector<int>> cols(n);
    for (const auto& st : m_stencils) {
        int fr[JET_MAX];
        const int nf = free_indices(st, fr);
        for (int a = 0; a < nf; ++a)
            for (int b = 0; b < nf; ++b)
                if (fr[b] <= fr[a])
                    cols[fr[a]].push_back(fr[b]);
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
    auto& sl = m_slots.slots;
    auto& start = m_slots.slot_start;
    start.assign(m_stencils.size() + 1, 0);
    int fr[JET_MAX];
    for (std::size_t s = 0; s < m_stencils.size(); ++s) { // the sizes first: no spare capacity
        const auto nf = static_cast<std::size_t>(free_indices(m_stencils[s], fr));
        start[s + 1] = start[s] + nf * (nf + 1) / 2;
    }
    sl.clear();
    sl.shrink_to_fit();
    sl.reserve(start.back());
    for (const auto& st : m_stencils) {
        const int nf = free_indices(st, fr);
        for (int i = 0; i < nf; ++i)
            for (int j = 0; j <= i; ++j)
                sl.push_back(slot(std::min(fr[i], fr[j]), std::max(fr[i], fr[j])));
    }
}

} // namespace pdw::sim

// The rod network: construction, state (positions of vertices, frames), and the Objective
// interface Newton sees. Energies and assembly: network_energy.cpp; DoF layout and the sparse
// pattern: network_layout.cpp.
#include "sim/network.hpp"

#include "sim/energies.hpp"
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

namespace pdw::sim {

using namespace network_detail;

const char* to_string(ModelOptions::MacroKinematics k) {
    switch (k) {
    case ModelOptions::MacroKinematics::UniaxialStress:
        return "uniaxial-stress";
    case ModelOptions::MacroKinematics::LongStrip:
        return "long-strip";
    case ModelOptions::MacroKinematics::Authors:
        return "authors";
    }
    return "?";
}

bool parse_macro_kinematics(const std::string& name, ModelOptions::MacroKinematics& k) {
    using K = ModelOptions::MacroKinematics;
    for (K c : {K::UniaxialStress, K::LongStrip, K::Authors})
        if (name == to_string(c)) {
            k = c;
            return true;
        }
    return false;
}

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

RodNetwork::RodNetwork(const design::StrandGraph& graph, const Section& section,
                       const ModelOptions& options)
    : m_graph(graph), m_section(section), m_options(options),
      m_reference_derivatives(options.reference_derivatives) {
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

Vec3 RodNetwork::vertex_position(const RodVertex& v) const {
    return vertex_position(v, m_q);
}
Vec3 RodNetwork::vertex_position(const RodVertex& v, const std::vector<double>& q) const {
    Vec3 p{q[3 * v.node] + v.shift.x, q[3 * v.node + 1] + v.shift.y, q[3 * v.node + 2]};
    macro_shift(
        v.shift, [&](int d) { return q[d]; }, p.x, p.y);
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

void RodNetwork::transport_frame(std::size_t e) {
    const Rod& r = m_rods[m_edges[e].rod];
    Vec3 a = vertex_position(r.v[m_edges[e].k]), b = vertex_position(r.v[m_edges[e].k + 1]);
    V3<double> t{b.x - a.x, b.y - a.y, b.z - a.z};
    // Divided as edge_frame_jets divides, so that its aligned closed form applies.
    const double l = norm(t);
    t = {t.x / l, t.y / l, t.z / l};
    V3<double> told{m_ref_t[e][0], m_ref_t[e][1], m_ref_t[e][2]};
    V3<double> d{m_ref_d1[e][0], m_ref_d1[e][1], m_ref_d1[e][2]};
    if (1 + dot(told, t) > 1e-9)
        d = transport(d, told, t);
    d = d - scaled(dot(d, t), t);
    d = scaled(1.0 / norm(d), d);
    m_ref_t[e] = {t.x, t.y, t.z};
    m_ref_d1[e] = {d.x, d.y, d.z};
}

void RodNetwork::update_frames() {
    // Each edge's frame on its own (on the assembly's threads from 20 000 edges: a serial
    // 1-2 % of the 100 x 100 pull).
    const std::size_t ne = m_edges.size();
    const std::size_t parts =
        ne >= 20000 ? static_cast<std::size_t>(std::max(1, assembly_threads())) : 1;
    in_ranges(ne, parts, [&](std::size_t begin, std::size_t end) {
        for (std::size_t e = begin; e < end; ++e)
            transport_frame(e);
    });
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

double RodNetwork::dof_scale(std::size_t dof) const {
    // Lumped stiffness per DoF kind: positions EA / edge, angles EI / edge, slides EA / edge,
    // macro strain EA x cell size.
    const double h = m_options.max_edge_mm;
    const double EA = m_section.ea(), EI = m_section.youngs_modulus_mpa * m_section.i_in_plane();
    switch (m_kind[dof]) {
    case DofKind::X:
    case DofKind::Y:
    case DofKind::Z:
    case DofKind::Slide:
        return EA / h;
    case DofKind::Twist:
    case DofKind::JointX:
    case DofKind::JointY:
    case DofKind::JointZ:
        return EI / h;
    case DofKind::Macro:
        break;
    }
    return EA * std::sqrt(m_cell.area());
}

void RodNetwork::scale(std::vector<double>& d) const {
    d.resize(m_free_index.size());
    for (std::size_t i = 0; i < d.size(); ++i)
        d[i] = dof_scale(static_cast<std::size_t>(m_free_index[i]));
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

#pragma once
// Internal to the rod network's files (network*.cpp): a stencil (the DoFs one energy term
// reads), the helpers the kernels share, and the one macro-strain map of periodic images.

#include "sim/network.hpp"
#include "sim/rod_math.hpp"

#include <array>
#include <cassert>
#include <cmath>

namespace pdw::sim {

struct RodNetwork::Stencil {
    Term term = Term::Stretch;
    int rod = -1;
    int k = -1;     ///< Stretch / Arm: edge index within the rod; Bend: vertex index
    int joint = -1; ///< Arm
    bool arriving = false;
    std::array<double, 3> t_rest{}; ///< Arm: the strand's rest tangent at the joint (forward)
    int slide_a = -1, slide_b = -1; ///< SlideLimit / Regularizer
    double s_a = 0, s_b = 0;
    double gap = 0; ///< SlideLimit: the material distance it keeps (limit_gap)
    /// SlideLimit: the slider's rod and its vertices at the two features (-1: a corner).
    int limit_rod = -1;
    std::array<int, 2> limit_vtx{-1, -1};
    double stiff = 1; ///< Bend, Joint: bending/twisting multiplier (a channel's base)
    /// Stretch, Joint: the edge's two rod vertices; Bend: the previous edge's and the next
    /// edge's (three, or four where a closed rod's bend wraps round its closure vertex).
    std::array<int, 4> vtx{};
    int nv = 0;
    std::array<int, 2> edge{-1, -1}; ///< global edges whose twists it reads (Bend: both)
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

/// The inputs of one stencil's energy, gathered from the DoFs: what every kernel reads (the
/// positions, material coordinates and twists of its vertices and edges, a joint's rotation, a
/// sliding limit's coordinates). Derivatives are taken in these, which are linear in the DoFs.
template <class T> struct RodNetwork::Vars {
    V3<T> p[4];         ///< positions of Stencil::vtx
    T m[4];             ///< their material coordinates (read where the rest state is not cached)
    T twist[2];         ///< of Stencil::edge
    V3<T> w;            ///< Joint: rotation increment (planar: w.z only)
    T slide_a, slide_b; ///< SlideLimit / Regularizer: their sliding coordinates
};

namespace network_detail {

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

} // namespace network_detail

template <class T, class Get>
void RodNetwork::macro_shift(Vec2 shift, Get&& get, T& x, T& y) const {
    if (m_macro0 < 0 || (shift.x == 0 && shift.y == 0))
        return;
    // Macro strain (h0 along the loading direction d, h1 across it along n, h2 shear) applied
    // to the lattice shift: the image moves by (h0 d.s + h2 n.s) d + (h1 n.s + h2 d.s) n; the
    // long strip drops the shear's n part, the authors' kinematics its d part
    // (ModelOptions::MacroKinematics).
    const double c = std::cos(m_macro_theta), sn = std::sin(m_macro_theta);
    const double sd = c * shift.x + sn * shift.y, snn = -sn * shift.x + c * shift.y;
    T h0 = get(m_macro0), h1 = get(m_macro0 + 1), h2 = get(m_macro0 + 2);
    using K = ModelOptions::MacroKinematics;
    T a = h0 * sd, b = h1 * snn;
    if (m_options.macro != K::Authors)
        a = a + h2 * snn;
    if (m_options.macro != K::LongStrip)
        b = b + h2 * sd;
    x = x + a * c - b * sn;
    y = y + a * sn + b * c;
}

} // namespace pdw::sim

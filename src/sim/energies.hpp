#pragma once
// The energies of the rod network as free functions on small stencils, templated on the scalar
// (double for values, Jet<N> for exact gradients and Hessians). They know nothing of the model
// or the solver; src/sim/network.cpp gathers their inputs. Units: mm, N, N mm.

#include "sim/rod_math.hpp"

namespace pdw::sim {

/// Stretching of one edge of current length l and rest length L: ½ EA (l/L − 1)² L.
template <class T> T stretch_energy(const T& l, const T& L, double ea) {
    T strain = l / L - 1.0;
    return 0.5 * ea * strain * strain * L;
}

/// Material frame of an edge from a to b: the stored reference frame (tangent ref_t, first
/// director ref_d1) parallel-transported to the current tangent, turned by the twist theta.
template <class T>
Frame<T> material_frame(const V3<T>& a, const V3<T>& b, const V3<double>& ref_t,
                        const V3<double>& ref_d1, const T& theta) {
    using std::cos;
    using std::sin;
    V3<T> d = b - a;
    V3<T> t = scaled(1.0 / norm(d), d);
    V3<T> d1 = transport_const(ref_d1, ref_t, t);
    return {t, scaled(cos(theta), d1) + scaled(sin(theta), cross(t, d1))};
}

/// Bending (EI₁ out of plane, EI₂ in plane) and twisting (GJ) stiffnesses of the section.
struct RodStiffness {
    double ei_out = 0, ei_in = 0, gj = 0;
};

/// Bending and twisting between two consecutive frames over the Voronoi length lbar, relative
/// to the rest curvatures (k10, k20) and rest twist tw0 (Bergou et al. 2008):
/// (EI₁ (κ₁ − κ̄₁)² + EI₂ (κ₂ − κ̄₂)² + GJ (τ − τ̄)²) / 2 l̄.
template <class T>
T bend_twist_energy(const Frame<T>& a, const Frame<T>& b, const T& k10, const T& k20, const T& tw0,
                    const T& lbar, const RodStiffness& k) {
    T k1, k2, tw;
    bend_twist_measures(a, b, k1, k2, tw);
    T d1 = k1 - k10, d2 = k2 - k20, dt = tw - tw0;
    return (k.ei_out * d1 * d1 + k.ei_in * d2 * d2 + k.gj * dt * dt) / (2.0 * lbar);
}

/// Signed discrete curvature between two unit tangents in the plane, 2 (a × b) / (1 + a · b):
/// the planar form of the curvature binormal (κ₂ = −κ for a planar rod with d₁ = z).
template <class T> T planar_curvature(const T& ax, const T& ay, const T& bx, const T& by) {
    return 2.0 * (ax * by - ay * bx) / (1.0 + ax * bx + ay * by);
}

/// Planar bending: EI (κ − κ̄)² / 2 l̄.
template <class T> T planar_bend_energy(const T& kappa, const T& kappa0, const T& lbar, double ei) {
    T d = kappa - kappa0;
    return ei * d * d / (2.0 * lbar);
}

/// Sliding limit: a one-sided cubic penalty EA/(3g²) · max(0, g − d)³ on the material distance
/// d between a channel and a feature fixed on its slider (C² at contact).
template <class T> T sliding_limit_energy(const T& d, double gap, double ea) {
    T p = gap - d;
    if (value_of(p) <= 0)
        return T(0.0);
    return (ea / (3 * gap * gap)) * p * p * p;
}

/// The friction-like regulariser on a sliding coordinate: ½ k δ².
template <class T> T sliding_regularizer_energy(const T& delta, double k) {
    return 0.5 * k * delta * delta;
}

} // namespace pdw::sim

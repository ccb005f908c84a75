#pragma once
// Small templated 3-vectors and the discrete-elastic-rod frame operations (internal to src/sim).

#include "sim/jet.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pdw::sim {

template <class T> struct V3 { T x, y, z; };
template <class T> V3<T> operator+(const V3<T>& a, const V3<T>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T> V3<T> operator-(const V3<T>& a, const V3<T>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T, class S> V3<T> scaled(const S& s, const V3<T>& a) {
    return {s * a.x, s * a.y, s * a.z};
}
template <class T> T dot(const V3<T>& a, const V3<T>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T> V3<T> cross(const V3<T>& a, const V3<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T> T norm(const V3<T>& a) {
    using std::sqrt;
    return sqrt(dot(a, a));
}
template <class T> V3<T> lift(const V3<double>& a) {
    return {T(a.x), T(a.y), T(a.z)};
}
// Mixed products with constant vectors: a jet times a double is far cheaper than a jet times a
// constant jet.
template <class T> T dot(const V3<T>& a, const V3<double>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T> V3<T> cross(const V3<T>& a, const V3<double>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double dot(const V3<double>& a, const V3<double>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline V3<double> cross(const V3<double>& a, const V3<double>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Parallel transport of u from unit t1 to unit t2 (the rotation about t1 x t2 taking t1 to t2).
template <class T, class U> V3<T> transport(const V3<U>& u, const V3<T>& t1, const V3<T>& t2) {
    V3<T> b = cross(t1, t2);
    T c = dot(t1, t2);
    V3<T> uu{T(u.x), T(u.y), T(u.z)};
    return scaled(c, uu) + cross(b, uu) + scaled(dot(b, uu) / (1.0 + c), b);
}
/// The same with a constant vector and a constant start tangent (the stored reference frame).
template <class T>
V3<T> transport_const(const V3<double>& u, const V3<double>& t1, const V3<T>& t2) {
    // b = t1 x t2 = -(t2 x t1); c = t1 . t2
    V3<T> b = scaled(-1.0, cross(t2, t1));
    T c = dot(t2, t1);
    V3<T> cu = scaled(c, lift<T>(u));
    return cu + cross(b, u) + scaled(dot(b, u) / (1.0 + c), b);
}

/// An orthonormal frame: tangent t and first material direction m1 (m2 = t x m1).
template <class T> struct Frame { V3<T> t, m1; };

/// Material curvatures (kappa1, kappa2) and twist between two consecutive frames (Bergou 2008):
/// curvature binormal kb = 2 ta x tb / (1 + ta.tb); kappa1 = (m2a + m2b)/2 . kb,
/// kappa2 = -(m1a + m1b)/2 . kb; twist = signed angle from transported m1a to m1b about tb.
template <class T>
void bend_twist_measures(const Frame<T>& a, const Frame<T>& b, T& k1, T& k2, T& tw) {
    using std::atan2;
    V3<T> kb = scaled(2.0 / (1.0 + dot(a.t, b.t)), cross(a.t, b.t));
    V3<T> m2a = cross(a.t, a.m1), m2b = cross(b.t, b.m1);
    k1 = 0.5 * dot(m2a + m2b, kb);
    k2 = -0.5 * dot(a.m1 + b.m1, kb);
    V3<T> p = transport(a.m1, a.t, b.t);
    tw = atan2(dot(cross(p, b.m1), b.t), dot(p, b.m1));
}

/// Rotation matrix exp([w]x) applied to v (Rodrigues; second-order series near zero, exact in
/// value, gradient and Hessian at w = 0 where Newton evaluates the joint derivatives).
template <class T> V3<T> rotate_by(const V3<T>& w, const V3<double>& v) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    T th2 = dot(w, w);
    V3<T> wxv = cross(w, v);
    if (value_of(th2) < 1e-16)
        return lift<T>(v) + wxv + scaled(0.5, cross(w, wxv));
    T th = sqrt(th2);
    T a = sin(th) / th, b = (1.0 - cos(th)) / th2;
    return lift<T>(v) + scaled(a, wxv) + scaled(b, cross(w, wxv));
}

/// The rotation vector w with exp([w]x) = R (R row-major, a rotation): the inverse of rotate_by
/// for angles below pi; zero for the identity.
inline V3<double> rotation_vector(const std::array<double, 9>& R) {
    const double c = std::clamp(0.5 * (R[0] + R[4] + R[8] - 1), -1.0, 1.0);
    const double th = std::acos(c);
    // The skew part (R - R^T) / 2 = sin(th) [axis]x.
    V3<double> s{0.5 * (R[7] - R[5]), 0.5 * (R[2] - R[6]), 0.5 * (R[3] - R[1])};
    const double sn = std::sin(th);
    const double f = th < 1e-6 ? 1 + th * th / 6 : th / sn; // th / sin(th)
    return scaled(f, s);
}

} // namespace pdw::sim

#pragma once
// Second-order forward-mode derivatives (value, gradient, Hessian) of small stencil energies.
// Internal to src/sim: every energy is written once as a template on its scalar type and
// evaluated with double (value) or Jet<N> (exact gradient and Hessian in N seeded variables;
// N is a compile-time bound so the derivative loops vectorise). Tests check the results against
// central finite differences.

#include <cmath>

namespace pdw::sim {

/// Most free DoFs one stencil has (a bending stencil: 3 nodes, 2 twists, 3 sliding coordinates,
/// 3 macro-strain components, plus slack).
constexpr int JET_MAX = 20;

template <int N> struct Jet {
    static constexpr int T = N * (N + 1) / 2;
    double v = 0;
    double g[N];
    double h[T]; ///< lower triangle, row-major: (i, j) with j <= i at i * (i + 1) / 2 + j

    Jet() : Jet(0.0) {}
    Jet(double value) : v(value) { // NOLINT: implicit from double, like a scalar
        for (int i = 0; i < N; ++i)
            g[i] = 0;
        for (int k = 0; k < T; ++k)
            h[k] = 0;
    }
    static Jet variable(double value, int index) {
        Jet j(value);
        j.g[index] = 1;
        return j;
    }
};

/// r = f(a) with f' = d1, f'' = d2 at a.v.
template <int N> inline Jet<N> chain1(const Jet<N>& a, double f, double d1, double d2) {
    Jet<N> r;
    r.v = f;
    for (int i = 0; i < N; ++i)
        r.g[i] = d1 * a.g[i];
    for (int i = 0, k = 0; i < N; ++i)
        for (int j = 0; j <= i; ++j, ++k)
            r.h[k] = d1 * a.h[k] + d2 * a.g[i] * a.g[j];
    return r;
}

/// r = f(a, b) with partial derivatives fa, fb, faa, fab, fbb.
template <int N>
inline Jet<N> chain2(const Jet<N>& a, const Jet<N>& b, double f, double fa, double fb, double faa,
                     double fab, double fbb) {
    Jet<N> r;
    r.v = f;
    for (int i = 0; i < N; ++i)
        r.g[i] = fa * a.g[i] + fb * b.g[i];
    for (int i = 0, k = 0; i < N; ++i)
        for (int j = 0; j <= i; ++j, ++k)
            r.h[k] = fa * a.h[k] + fb * b.h[k] + faa * a.g[i] * a.g[j] +
                     fab * (a.g[i] * b.g[j] + b.g[i] * a.g[j]) + fbb * b.g[i] * b.g[j];
    return r;
}

template <int N> inline Jet<N> operator+(const Jet<N>& a, const Jet<N>& b) {
    Jet<N> r;
    r.v = a.v + b.v;
    for (int i = 0; i < N; ++i)
        r.g[i] = a.g[i] + b.g[i];
    for (int k = 0; k < Jet<N>::T; ++k)
        r.h[k] = a.h[k] + b.h[k];
    return r;
}
template <int N> inline Jet<N> operator-(const Jet<N>& a, const Jet<N>& b) {
    Jet<N> r;
    r.v = a.v - b.v;
    for (int i = 0; i < N; ++i)
        r.g[i] = a.g[i] - b.g[i];
    for (int k = 0; k < Jet<N>::T; ++k)
        r.h[k] = a.h[k] - b.h[k];
    return r;
}
template <int N> inline Jet<N> operator-(const Jet<N>& a) {
    return chain1(a, -a.v, -1, 0);
}
template <int N> inline Jet<N> operator*(const Jet<N>& a, const Jet<N>& b) {
    Jet<N> r;
    r.v = a.v * b.v;
    for (int i = 0; i < N; ++i)
        r.g[i] = b.v * a.g[i] + a.v * b.g[i];
    for (int i = 0, k = 0; i < N; ++i)
        for (int j = 0; j <= i; ++j, ++k)
            r.h[k] = b.v * a.h[k] + a.v * b.h[k] + a.g[i] * b.g[j] + b.g[i] * a.g[j];
    return r;
}
template <int N> inline Jet<N> operator*(double s, const Jet<N>& a) {
    Jet<N> r;
    r.v = s * a.v;
    for (int i = 0; i < N; ++i)
        r.g[i] = s * a.g[i];
    for (int k = 0; k < Jet<N>::T; ++k)
        r.h[k] = s * a.h[k];
    return r;
}
template <int N> inline Jet<N> operator*(const Jet<N>& a, double s) {
    return s * a;
}
template <int N> inline Jet<N> operator+(const Jet<N>& a, double s) {
    Jet<N> r = a;
    r.v += s;
    return r;
}
template <int N> inline Jet<N> operator+(double s, const Jet<N>& a) {
    return a + s;
}
template <int N> inline Jet<N> operator-(const Jet<N>& a, double s) {
    return a + (-s);
}
template <int N> inline Jet<N> operator-(double s, const Jet<N>& a) {
    return chain1(a, s - a.v, -1, 0);
}
template <int N> inline Jet<N> operator/(const Jet<N>& a, const Jet<N>& b) {
    double ib = 1.0 / b.v;
    return chain2(a, b, a.v * ib, ib, -a.v * ib * ib, 0, -ib * ib, 2 * a.v * ib * ib * ib);
}
template <int N> inline Jet<N> operator/(const Jet<N>& a, double s) {
    return a * (1.0 / s);
}
template <int N> inline Jet<N> operator/(double s, const Jet<N>& a) {
    double ia = 1.0 / a.v;
    return chain1(a, s * ia, -s * ia * ia, 2 * s * ia * ia * ia);
}
template <int N> inline Jet<N> sqrt(const Jet<N>& a) {
    double s = std::sqrt(a.v);
    return chain1(a, s, 0.5 / s, -0.25 / (s * a.v));
}
template <int N> inline Jet<N> sin(const Jet<N>& a) {
    double s = std::sin(a.v), c = std::cos(a.v);
    return chain1(a, s, c, -s);
}
template <int N> inline Jet<N> cos(const Jet<N>& a) {
    double s = std::sin(a.v), c = std::cos(a.v);
    return chain1(a, c, -s, -c);
}
template <int N> inline Jet<N> atan2(const Jet<N>& y, const Jet<N>& x) {
    double r2 = x.v * x.v + y.v * y.v, i2 = 1.0 / (r2 * r2);
    return chain2(y, x, std::atan2(y.v, x.v), x.v / r2, -y.v / r2, -2 * x.v * y.v * i2,
                  (y.v * y.v - x.v * x.v) * i2, 2 * x.v * y.v * i2);
}
template <int N> inline double value_of(const Jet<N>& a) {
    return a.v;
}
inline double value_of(double a) {
    return a;
}

} // namespace pdw::sim

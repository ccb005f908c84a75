#pragma once
// Second-order forward-mode derivatives (value, gradient, Hessian) of small stencil energies.
// Internal to src/sim: every energy is written once as a template on its scalar type and
// evaluated with double (value) or Jet (exact gradient and Hessian). Tests check the results
// against central finite differences.

#include <cassert>
#include <cmath>

namespace pdw::sim {

/// Most free DoFs one stencil has (a bending stencil: 3 nodes, 2 twists, 3 sliding coordinates,
/// 3 macro-strain components, plus slack).
constexpr int JET_MAX = 20;
constexpr int JET_TRI = JET_MAX * (JET_MAX + 1) / 2;

/// The number of seeded variables of the stencil being evaluated (set by JetScope).
inline thread_local int jet_n = 0;

struct Jet {
    double v = 0;
    double g[JET_MAX];
    double h[JET_TRI]; ///< lower triangle, row-major: (i, j) with j <= i at i * (i + 1) / 2 + j

    Jet() : Jet(0.0) {}
    Jet(double value) : v(value) { // NOLINT: implicit from double, like a scalar
        for (int i = 0; i < jet_n; ++i)
            g[i] = 0;
        for (int k = 0, e = jet_n * (jet_n + 1) / 2; k < e; ++k)
            h[k] = 0;
    }
    static Jet variable(double value, int index) {
        Jet j(value);
        j.g[index] = 1;
        return j;
    }
};

/// Sets the number of seeded variables for the jets created in its lifetime.
struct JetScope {
    int saved;
    explicit JetScope(int n) : saved(jet_n) {
        assert(n <= JET_MAX);
        jet_n = n;
    }
    ~JetScope() { jet_n = saved; }
    JetScope(const JetScope&) = delete;
    JetScope& operator=(const JetScope&) = delete;
};

/// r = f(a) with f' = d1, f'' = d2 at a.v.
inline Jet chain1(const Jet& a, double f, double d1, double d2) {
    Jet r;
    r.v = f;
    const int n = jet_n;
    for (int i = 0; i < n; ++i)
        r.g[i] = d1 * a.g[i];
    for (int i = 0, k = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j, ++k)
            r.h[k] = d1 * a.h[k] + d2 * a.g[i] * a.g[j];
    return r;
}

/// r = f(a, b) with partial derivatives fa, fb, faa, fab, fbb.
inline Jet chain2(const Jet& a, const Jet& b, double f, double fa, double fb, double faa,
                  double fab, double fbb) {
    Jet r;
    r.v = f;
    const int n = jet_n;
    for (int i = 0; i < n; ++i)
        r.g[i] = fa * a.g[i] + fb * b.g[i];
    for (int i = 0, k = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j, ++k)
            r.h[k] = fa * a.h[k] + fb * b.h[k] + faa * a.g[i] * a.g[j] +
                     fab * (a.g[i] * b.g[j] + b.g[i] * a.g[j]) + fbb * b.g[i] * b.g[j];
    return r;
}

inline Jet operator+(const Jet& a, const Jet& b) {
    Jet r;
    r.v = a.v + b.v;
    const int n = jet_n;
    for (int i = 0; i < n; ++i)
        r.g[i] = a.g[i] + b.g[i];
    for (int k = 0, e = n * (n + 1) / 2; k < e; ++k)
        r.h[k] = a.h[k] + b.h[k];
    return r;
}
inline Jet operator-(const Jet& a, const Jet& b) {
    Jet r;
    r.v = a.v - b.v;
    const int n = jet_n;
    for (int i = 0; i < n; ++i)
        r.g[i] = a.g[i] - b.g[i];
    for (int k = 0, e = n * (n + 1) / 2; k < e; ++k)
        r.h[k] = a.h[k] - b.h[k];
    return r;
}
inline Jet operator-(const Jet& a) {
    return chain1(a, -a.v, -1, 0);
}
inline Jet operator*(const Jet& a, const Jet& b) {
    return chain2(a, b, a.v * b.v, b.v, a.v, 0, 1, 0);
}
inline Jet operator*(double s, const Jet& a) {
    return chain1(a, s * a.v, s, 0);
}
inline Jet operator*(const Jet& a, double s) {
    return chain1(a, s * a.v, s, 0);
}
inline Jet operator+(const Jet& a, double s) {
    Jet r = a;
    r.v += s;
    return r;
}
inline Jet operator+(double s, const Jet& a) {
    return a + s;
}
inline Jet operator-(const Jet& a, double s) {
    return a + (-s);
}
inline Jet operator-(double s, const Jet& a) {
    return chain1(a, s - a.v, -1, 0);
}
inline Jet operator/(const Jet& a, const Jet& b) {
    double ib = 1.0 / b.v;
    return chain2(a, b, a.v * ib, ib, -a.v * ib * ib, 0, -ib * ib, 2 * a.v * ib * ib * ib);
}
inline Jet operator/(const Jet& a, double s) {
    return a * (1.0 / s);
}
inline Jet operator/(double s, const Jet& a) {
    double ia = 1.0 / a.v;
    return chain1(a, s * ia, -s * ia * ia, 2 * s * ia * ia * ia);
}
inline Jet& operator+=(Jet& a, const Jet& b) {
    return a = a + b;
}
inline Jet& operator-=(Jet& a, const Jet& b) {
    return a = a - b;
}
inline Jet sqrt(const Jet& a) {
    double s = std::sqrt(a.v);
    return chain1(a, s, 0.5 / s, -0.25 / (s * a.v));
}
inline Jet sin(const Jet& a) {
    double s = std::sin(a.v), c = std::cos(a.v);
    return chain1(a, s, c, -s);
}
inline Jet cos(const Jet& a) {
    double s = std::sin(a.v), c = std::cos(a.v);
    return chain1(a, c, -s, -c);
}
inline Jet atan2(const Jet& y, const Jet& x) {
    double r2 = x.v * x.v + y.v * y.v, i2 = 1.0 / (r2 * r2);
    return chain2(y, x, std::atan2(y.v, x.v), x.v / r2, -y.v / r2, -2 * x.v * y.v * i2,
                  (y.v * y.v - x.v * x.v) * i2, 2 * x.v * y.v * i2);
}
inline double value_of(const Jet& a) {
    return a.v;
}
inline double value_of(double a) {
    return a;
}

} // namespace pdw::sim

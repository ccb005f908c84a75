#pragma once
// Derivatives by composition (internal to src/sim): an energy F(z) of a few intermediate
// quantities z_k, each a function of some of a stencil's inputs whose gradient and Hessian are
// known in closed form or from a small jet over those inputs alone. Then
//   grad E = sum_k F_k grad z_k,   Hess E = sum_k F_k Hess z_k + sum_kl F_kl grad z_k grad z_l^T,
// which costs a small jet over the K intermediates instead of one over all inputs.
//
// The 3D bending and twisting energy (Bergou et al. 2008, as bend_twist_measures) depends on
// its two material frames (t, m1, m2) only through seven dot products between them: with
// D_uv = u_a . v_b,
//   kappa1 = (D_1t - D_t1) / (1 + D_tt),   kappa2 = (D_2t - D_t2) / (1 + D_tt),
//   twist  = atan2(Y, X),  X = D_tt D_11 - D_1t D_t1 - D_2t D_t2 / (1 + D_tt),
//                          Y = -D_tt D_12 + D_1t D_t2 - D_2t D_t1 / (1 + D_tt)
// (the transported m1_a against m1_b about t_b, expanded). Each frame is a function of 3 or 4
// inputs (an edge vector and its twist; a joint's rotation), so each D is a bilinear form of
// two small jets.

#include "sim/jet.hpp"
#include "sim/rod_math.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace pdw::sim {

/// One intermediate quantity: value, gradient and lower-triangle Hessian over `n` of the
/// stencil's inputs (their indices `idx`, distinct).
struct Partial {
    double v = 0;
    int n = 0;
    int idx[8];
    double g[8];
    double h[36];
};

/// Lower-triangle accumulation into a Hessian over all inputs.
inline void add_lower(double* h, int r, int c, double v) {
    if (r < c)
        std::swap(r, c);
    h[r * (r + 1) / 2 + c] += v;
}

/// Whether idx[0..n) is 0, 1, ..., n - 1: a kernel's own inputs in the stencil's numbering
/// (a bend's, a planar kernel's), where its lower triangle adds to h entry for entry.
inline bool in_order(const int* idx, int n) {
    for (int i = 0; i < n; ++i)
        if (idx[i] != i)
            return false;
    return true;
}

/// g[idx[r]] += gl[r] and the lower triangle hl over the n inputs idx into h.
inline void add_over(const int* idx, int n, const double* gl, const double* hl, double* g,
                     double* h) {
    if (in_order(idx, n)) {
        for (int r = 0; r < n; ++r)
            g[r] += gl[r];
        for (int t = 0; t < n * (n + 1) / 2; ++t)
            h[t] += hl[t];
        return;
    }
    for (int r = 0, t = 0; r < n; ++r) {
        g[idx[r]] += gl[r];
        for (int q = 0; q <= r; ++q, ++t)
            add_lower(h, idx[r], idx[q], hl[t]);
    }
}

/// Adds the derivatives of F(z_0, ..., z_{K-1}) (F's jet over the intermediates) to g and h,
/// densely over the union of the intermediates' inputs (at most 20):
/// H = sum_k F_k H_k + G^T F_zz G with G the K gradients as rows.
template <int K> void compose(const Jet<K>& F, const Partial* z, double* g, double* h) {
    if constexpr (K == 1) { // one intermediate: F' grad z, F' H_z + F'' grad z grad z^T
        const Partial& a = z[0];
        double gl[8], hl[36];
        for (int i = 0, t = 0; i < a.n; ++i) {
            gl[i] = F.g[0] * a.g[i];
            for (int j = 0; j <= i; ++j, ++t)
                hl[t] = F.g[0] * a.h[t] + F.h[0] * a.g[i] * a.g[j];
        }
        add_over(a.idx, a.n, gl, hl, g, h);
        return;
    }
    constexpr int U = 20;
    int uidx[U], nu = 0;
    int pos[K][8]; // each intermediate's inputs in the union
    for (int k = 0; k < K; ++k) {
        // The common case first: the same inputs as the previous intermediate.
        bool same = k > 0 && z[k].n == z[k - 1].n;
        for (int i = 0; same && i < z[k].n; ++i)
            same = z[k].idx[i] == z[k - 1].idx[i];
        for (int i = 0; i < z[k].n; ++i) {
            if (same) {
                pos[k][i] = pos[k - 1][i];
                continue;
            }
            int u = 0;
            while (u < nu && uidx[u] != z[k].idx[i])
                ++u;
            if (u == nu) {
                assert(nu < U);
                uidx[nu++] = z[k].idx[i];
            }
            pos[k][i] = u;
        }
    }
    double G[K][U], hl[U * (U + 1) / 2], gu[U];
    for (int k = 0; k < K; ++k)
        for (int u = 0; u < nu; ++u)
            G[k][u] = 0;
    for (int t = 0; t < nu * (nu + 1) / 2; ++t)
        hl[t] = 0;
    for (int u = 0; u < nu; ++u)
        gu[u] = 0;
    for (int k = 0; k < K; ++k) {
        const Partial& a = z[k];
        const double fk = F.g[k];
        for (int i = 0, t = 0; i < a.n; ++i) {
            const int ui = pos[k][i];
            G[k][ui] = a.g[i];
            gu[ui] += fk * a.g[i];
            for (int j = 0; j <= i; ++j, ++t) {
                int r = ui, c = pos[k][j];
                if (r < c)
                    std::swap(r, c);
                hl[r * (r + 1) / 2 + c] += fk * a.h[t];
            }
        }
    }
    for (int k = 0; k < K; ++k) {
        double w[U];
        for (int u = 0; u < nu; ++u) {
            double acc = 0;
            for (int l = 0; l < K; ++l)
                acc += F.h[k >= l ? k * (k + 1) / 2 + l : l * (l + 1) / 2 + k] * G[l][u];
            w[u] = acc;
        }
        for (int r = 0, t = 0; r < nu; ++r) {
            const double gr = G[k][r];
            if (gr == 0) {
                t += r + 1;
                continue;
            }
            for (int c = 0; c <= r; ++c, ++t)
                hl[t] += gr * w[c];
        }
    }
    add_over(uidx, nu, gu, hl, g, h);
}

/// A jet's derivatives as a Partial over the inputs idx[0..N).
template <int N> Partial partial_of(const Jet<N>& j, const int* idx) {
    Partial p;
    p.v = j.v;
    p.n = N;
    for (int i = 0; i < N; ++i) {
        p.idx[i] = idx[i];
        p.g[i] = j.g[i];
    }
    for (int t = 0; t < N * (N + 1) / 2; ++t)
        p.h[t] = j.h[t];
    return p;
}

/// u . v for vectors of jets in disjoint inputs (u's NA inputs ia, v's NB inputs ib): a
/// bilinear form, its Hessian block between the two the outer product of their gradients.
template <int NA, int NB>
Partial dot_partial(const V3<Jet<NA>>& u, const int* ia, const V3<Jet<NB>>& w, const int* ib) {
    static_assert(NA + NB <= 8, "Partial holds 8 inputs");
    const Jet<NA>* uc[3] = {&u.x, &u.y, &u.z};
    const Jet<NB>* wc[3] = {&w.x, &w.y, &w.z};
    Partial p;
    p.n = NA + NB;
    for (int i = 0; i < NA; ++i)
        p.idx[i] = ia[i];
    for (int j = 0; j < NB; ++j)
        p.idx[NA + j] = ib[j];
    for (double& x : p.g)
        x = 0;
    for (double& x : p.h)
        x = 0;
    p.v = 0;
    for (int c = 0; c < 3; ++c) {
        const Jet<NA>& a = *uc[c];
        const Jet<NB>& b = *wc[c];
        p.v += a.v * b.v;
        for (int i = 0; i < NA; ++i)
            p.g[i] += b.v * a.g[i];
        for (int j = 0; j < NB; ++j)
            p.g[NA + j] += a.v * b.g[j];
        for (int i = 0, t = 0; i < NA; ++i)
            for (int j = 0; j <= i; ++j, ++t)
                p.h[i * (i + 1) / 2 + j] += b.v * a.h[t];
        for (int j = 0; j < NB; ++j) {
            const int r = NA + j;
            double* row = p.h + r * (r + 1) / 2;
            for (int i = 0; i < NA; ++i)
                row[i] += b.g[j] * a.g[i];
            for (int k = 0; k <= j; ++k)
                row[NA + k] += a.v * b.h[j * (j + 1) / 2 + k];
        }
    }
    return p;
}

/// A vector of jets' values.
template <int N> V3<double> value_of(const V3<Jet<N>>& v) {
    return {v.x.v, v.y.v, v.z.v};
}

/// A material frame with m2 = t x m1, as jets.
template <int N> struct FrameJets { V3<Jet<N>> t, m1, m2; };

template <int N> FrameJets<N> frame_jets(const Frame<Jet<N>>& f) {
    return {f.t, f.m1, cross(f.t, f.m1)};
}

/// The seven dot products between frames a (inputs ia) and b (inputs ib), in the order
/// D_tt, D_1t, D_t1, D_2t, D_t2, D_11, D_12.
template <int NA, int NB>
void frame_dots(const FrameJets<NA>& a, const int* ia, const FrameJets<NB>& b, const int* ib,
                Partial* d) {
    d[0] = dot_partial(a.t, ia, b.t, ib);
    d[1] = dot_partial(a.m1, ia, b.t, ib);
    d[2] = dot_partial(a.t, ia, b.m1, ib);
    d[3] = dot_partial(a.m2, ia, b.t, ib);
    d[4] = dot_partial(a.t, ia, b.m2, ib);
    d[5] = dot_partial(a.m1, ia, b.m1, ib);
    d[6] = dot_partial(a.m1, ia, b.m2, ib);
}

/// The material frame of an edge (material_frame: the stored reference frame transported to
/// the edge's tangent, turned by its twist) as jets over the edge vector e (variables 0-2) and
/// the twist theta (variable 3), by hand: the tangent t = e / |e| and the transported reference
/// directors d1, d2 (d2 = t x d1: parallel transport is a rotation) are jets over e alone, and
/// the twist turns them, m1 = cos(theta) d1 + sin(theta) d2, m2 = t x m1 = -sin(theta) d1 +
/// cos(theta) d2, so its derivatives are the frame itself: dm1/dtheta = m2, dm2/dtheta = -m1.
inline FrameJets<4> edge_frame_jets(const double* e, const V3<double>& ref_t,
                                    const V3<double>& ref_d1, double theta) {
    using J = Jet<3>;
    // t_i = e_i / l: dt_i/de_j = (d_ij - t_i t_j) / l, and
    // d2t_i/de_j de_k = (3 t_i t_j t_k - d_ij t_k - d_ik t_j - d_jk t_i) / l^2.
    const double l = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    const double tv[3] = {e[0] / l, e[1] / l, e[2] / l}, il = 1 / l, il2 = il * il;
    J t[3];
    for (int i = 0; i < 3; ++i) {
        t[i].v = tv[i];
        for (int j = 0; j < 3; ++j)
            t[i].g[j] = ((i == j ? 1.0 : 0.0) - tv[i] * tv[j]) * il;
        for (int j = 0, q = 0; j < 3; ++j)
            for (int k = 0; k <= j; ++k, ++q)
                t[i].h[q] = (3 * tv[i] * tv[j] * tv[k] - (i == j ? tv[k] : 0.0) -
                             (i == k ? tv[j] : 0.0) - (j == k ? tv[i] : 0.0)) *
                            il2;
    }
    V3<J> d1, d2;
    if (ref_t.x == tv[0] && ref_t.y == tv[1] && ref_t.z == tv[2]) {
        // The reference frame is at the edge's tangent (update_frames after every Newton
        // step): b = 0, c = 1 and dc = 0 there, so transport_const's jets reduce to
        // dT(u)/de_j = -t u_j / l and
        // d2T(u)/de_j de_k = ((t_j t_k - d_jk) u + t (u_j t_k + u_k t_j)
        //                     + (v_j [t]x e_k + v_k [t]x e_j) / 2) / l^2, v = u x t,
        // for a director u normal to t.
        const double X[3][3] = {{0, -tv[2], tv[1]}, {tv[2], 0, -tv[0]}, {-tv[1], tv[0], 0}};
        auto transported = [&](const V3<double>& uv) {
            const double u[3] = {uv.x, uv.y, uv.z};
            const V3<double> uxt = cross(uv, ref_t); // ref_t is t here
            const double v[3] = {uxt.x, uxt.y, uxt.z};
            J r[3];
            for (int i = 0; i < 3; ++i) {
                r[i].v = u[i];
                for (int j = 0; j < 3; ++j)
                    r[i].g[j] = -tv[i] * u[j] * il;
                for (int j = 0, q = 0; j < 3; ++j)
                    for (int k = 0; k <= j; ++k, ++q)
                        r[i].h[q] = ((tv[j] * tv[k] - (j == k ? 1.0 : 0.0)) * u[i] +
                                     tv[i] * (u[j] * tv[k] + u[k] * tv[j]) +
                                     0.5 * (v[j] * X[i][k] + v[k] * X[i][j])) *
                                    il2;
            }
            return V3<J>{r[0], r[1], r[2]};
        };
        d1 = transported(ref_d1);
        d2 = transported(cross(ref_t, ref_d1));
    } else {
        // transport_const for both directors, sharing b = ref_t x t, c = ref_t . t and
        // 1 / (1 + c): u -> c u + b x u + (b . u) / (1 + c) b.
        const V3<J> tj{t[0], t[1], t[2]};
        const V3<J> b = scaled(-1.0, cross(tj, ref_t));
        const J c = dot(tj, ref_t);
        const J k = 1.0 / (1.0 + c);
        auto transported = [&](const V3<double>& u) {
            return scaled(c, lift<J>(u)) + cross(b, u) + scaled(dot(b, u) * k, b);
        };
        d1 = transported(ref_d1);
        d2 = transported(cross(ref_t, ref_d1));
    }
    const double cs = std::cos(theta), sn = std::sin(theta);
    // m = p d1 + q d2 with (p, q) = (cos, sin) for m1 and (-sin, cos) for m2; its theta
    // derivative is the other director (dm1 = m2, dm2 = -m1).
    auto turned = [&](const J& u1, const J& u2, double p, double q, double dp, double dq) {
        Jet<4> r;
        r.v = p * u1.v + q * u2.v;
        for (int i = 0; i < 3; ++i)
            r.g[i] = p * u1.g[i] + q * u2.g[i];
        r.g[3] = dp * u1.v + dq * u2.v;
        for (int q3 = 0; q3 < 6; ++q3)
            r.h[q3] = p * u1.h[q3] + q * u2.h[q3];
        for (int i = 0; i < 3; ++i)
            r.h[6 + i] = dp * u1.g[i] + dq * u2.g[i];
        r.h[9] = -r.v; // d2 m / d theta^2 = -m
        return r;
    };
    auto lifted = [](const J& u) { // a jet over e alone, in the four variables
        Jet<4> r;
        r.v = u.v;
        for (int i = 0; i < 3; ++i)
            r.g[i] = u.g[i];
        r.g[3] = 0;
        for (int q = 0; q < 6; ++q)
            r.h[q] = u.h[q];
        for (int q = 6; q < 10; ++q)
            r.h[q] = 0;
        return r;
    };
    FrameJets<4> f;
    f.t = {lifted(t[0]), lifted(t[1]), lifted(t[2])};
    f.m1 = {turned(d1.x, d2.x, cs, sn, -sn, cs), turned(d1.y, d2.y, cs, sn, -sn, cs),
            turned(d1.z, d2.z, cs, sn, -sn, cs)};
    f.m2 = {turned(d1.x, d2.x, -sn, cs, -cs, -sn), turned(d1.y, d2.y, -sn, cs, -cs, -sn),
            turned(d1.z, d2.z, -sn, cs, -cs, -sn)};
    return f;
}

/// A joint's frame turned by the rotation vector w from the frame (t, m1) (rotate_by: t' =
/// exp([w]x) t, m1' = exp([w]x) m1, m2' = t' x m1'), as jets over w. At w = 0, where Newton
/// assembles (the rotations are folded into the frames after every step), in closed form: the
/// first derivatives e_i x v, the second 1/2 (e_i x (e_j x v) + e_j x (e_i x v)) =
/// 1/2 (e_j v_i + e_i v_j) - d_ij v, and m2' = exp([w]x) (t x m1) (a rotation keeps cross
/// products). Elsewhere by rotate_by's jets.
inline FrameJets<3> joint_frame_jets(const V3<double>& t, const V3<double>& m1,
                                     const V3<double>& w) {
    using J = Jet<3>;
    if (w.x != 0 || w.y != 0 || w.z != 0) {
        const V3<J> wj{J::variable(w.x, 0), J::variable(w.y, 1), J::variable(w.z, 2)};
        return frame_jets(Frame<J>{rotate_by(wj, t), rotate_by(wj, m1)});
    }
    auto at_zero = [](const V3<double>& v) {
        const double vc[3] = {v.x, v.y, v.z};
        J r[3];
        for (int c = 0; c < 3; ++c) {
            r[c].v = vc[c];
            // (e_i x v)_c for i = 0, 1, 2.
            const int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            r[c].g[c] = 0;
            r[c].g[c1] = vc[c2];  // (e_c1 x v)_c = eps(c, c1, c2) v_c2 = v_c2
            r[c].g[c2] = -vc[c1]; // (e_c2 x v)_c = eps(c, c2, c1) v_c1 = -v_c1
            for (int i = 0, q = 0; i < 3; ++i)
                for (int j = 0; j <= i; ++j, ++q)
                    r[c].h[q] = 0.5 * ((c == j ? vc[i] : 0.0) + (c == i ? vc[j] : 0.0)) -
                                (i == j ? vc[c] : 0.0);
        }
        return V3<J>{r[0], r[1], r[2]};
    };
    return {at_zero(t), at_zero(m1), at_zero(cross(t, m1))};
}

/// The derivatives of F(D) (F's jet over the seven frame dot products, frame_dots' order)
/// added to g and h over the frames' inputs ia (NA, frame a's) and ib (NB, frame b's), without
/// forming the dots' own Hessians: each D_k = u . w is bilinear in a vector u of frame a and w
/// of frame b, so sum_k F_k Hess D_k is, per vector of a and component, one weighted Hessian of
/// that component (and the same for b) plus the outer products of the two frames' gradients.
/// Equals frame_dots then compose<7> (tested).
template <int NA, int NB>
void bend_twist_of_frames(const Jet<7>& F, const FrameJets<NA>& a, const int* ia,
                          const FrameJets<NB>& b, const int* ib, double* g, double* h) {
    constexpr int N = NA + NB;
    // Which vector of a (u) and of b (w) each dot pairs: t, m1, m2 = 0, 1, 2.
    constexpr int U[7] = {0, 1, 0, 2, 0, 1, 1}, W[7] = {0, 0, 1, 0, 2, 1, 2};
    // The frames' vectors' components: A[v][c] of a, B[v][c] of b.
    const Jet<NA>* A[3][3] = {
        {&a.t.x, &a.t.y, &a.t.z}, {&a.m1.x, &a.m1.y, &a.m1.z}, {&a.m2.x, &a.m2.y, &a.m2.z}};
    const Jet<NB>* B[3][3] = {
        {&b.t.x, &b.t.y, &b.t.z}, {&b.m1.x, &b.m1.y, &b.m1.z}, {&b.m2.x, &b.m2.y, &b.m2.z}};
    // The dots' gradients G (rows) over the N inputs.
    double G[7][N];
    for (int k = 0; k < 7; ++k) {
        for (int i = 0; i < N; ++i)
            G[k][i] = 0;
        for (int c = 0; c < 3; ++c) {
            const Jet<NA>& ua = *A[U[k]][c];
            const Jet<NB>& wb = *B[W[k]][c];
            for (int i = 0; i < NA; ++i)
                G[k][i] += wb.v * ua.g[i];
            for (int j = 0; j < NB; ++j)
                G[k][NA + j] += ua.v * wb.g[j];
        }
    }
    double gl[N] = {}, hl[N * (N + 1) / 2] = {};
    for (int k = 0; k < 7; ++k)
        for (int i = 0; i < N; ++i)
            gl[i] += F.g[k] * G[k][i];
    // sum_k F_k Hess D_k: per vector and component of a, the weight sum_k F_k w_k,c on its
    // Hessian and the b-gradient sum_k F_k grad w_k,c on its gradient; of b, the weight
    // sum_k F_k u_k,c on its Hessian.
    for (int v = 0; v < 3; ++v)
        for (int c = 0; c < 3; ++c) {
            double wa = 0, bg[NB] = {};
            double wbw = 0;
            for (int k = 0; k < 7; ++k) {
                if (U[k] == v) {
                    const Jet<NB>& wb = *B[W[k]][c];
                    wa += F.g[k] * wb.v;
                    for (int j = 0; j < NB; ++j)
                        bg[j] += F.g[k] * wb.g[j];
                }
                if (W[k] == v)
                    wbw += F.g[k] * A[U[k]][c]->v;
            }
            const Jet<NA>& ua = *A[v][c];
            if (wa != 0)
                for (int t = 0; t < NA * (NA + 1) / 2; ++t)
                    hl[t] += wa * ua.h[t];
            for (int j = 0; j < NB; ++j) {
                double* row = hl + (NA + j) * (NA + j + 1) / 2;
                for (int i = 0; i < NA; ++i)
                    row[i] += bg[j] * ua.g[i];
            }
            if (wbw != 0) {
                const Jet<NB>& wb = *B[v][c];
                for (int j = 0, t = 0; j < NB; ++j) {
                    double* row = hl + (NA + j) * (NA + j + 1) / 2 + NA;
                    for (int q = 0; q <= j; ++q, ++t)
                        row[q] += wbw * wb.h[t];
                }
            }
        }
    // G^T F_zz G (F_zz expanded to a full 7 x 7 once).
    double Fzz[7][7];
    for (int k = 0, t = 0; k < 7; ++k)
        for (int l = 0; l <= k; ++l, ++t)
            Fzz[k][l] = Fzz[l][k] = F.h[t];
    double P[7][N]; // F_zz G
    for (int k = 0; k < 7; ++k)
        for (int i = 0; i < N; ++i) {
            double acc = 0;
            for (int l = 0; l < 7; ++l)
                acc += Fzz[k][l] * G[l][i];
            P[k][i] = acc;
        }
    for (int r = 0, t = 0; r < N; ++r) // each entry summed over the dots in a register
        for (int q = 0; q <= r; ++q, ++t) {
            double acc = 0;
            for (int k = 0; k < 7; ++k)
                acc += G[k][r] * P[k][q];
            hl[t] += acc;
        }
    int idx[N];
    for (int i = 0; i < NA; ++i)
        idx[i] = ia[i];
    for (int j = 0; j < NB; ++j)
        idx[NA + j] = ib[j];
    add_over(idx, N, gl, hl, g, h);
}

/// Bending and twisting energy as a function of the seven frame dot products (frame_dots'
/// order), equal to bend_twist_energy of the two frames; the rest quantities (R) constants or
/// intermediates themselves.
template <class T, class R>
T bend_twist_of_dots(const T* D, const R& k10, const R& k20, const R& tw0, const R& lbar,
                     double ei_out, double ei_in, double gj) {
    using std::atan2;
    const T inv = 1.0 / (1.0 + D[0]);
    const T k1 = (D[1] - D[2]) * inv, k2 = (D[3] - D[4]) * inv;
    const T X = D[0] * D[5] - D[1] * D[2] - D[3] * D[4] * inv;
    const T Y = D[1] * D[4] - D[0] * D[6] - D[3] * D[2] * inv;
    const T tw = atan2(Y, X);
    const T d1 = k1 - k10, d2 = k2 - k20, dt = tw - tw0;
    return (ei_out * d1 * d1 + ei_in * d2 * d2 + gj * dt * dt) / (2.0 * lbar);
}

/// The bending and twisting measures of seven frame dot products and their gradients in them:
/// the curvatures are rational in D (kappa1 = (D1 - D2) / (1 + D0), kappa2 alike), the twist an
/// atan2 of two quadratics X, Y.
struct DotMeasures {
    double inv, inv2, inv3, n1, n2, k1, k2, X, Y, tw, tX, tY;
    double gk1[7], gk2[7], gX[7], gY[7], gt[7];
};
inline DotMeasures dot_measures(const double* D) {
    DotMeasures m;
    m.inv = 1.0 / (1.0 + D[0]);
    m.inv2 = m.inv * m.inv;
    m.inv3 = m.inv2 * m.inv;
    m.n1 = D[1] - D[2];
    m.n2 = D[3] - D[4];
    m.k1 = m.n1 * m.inv;
    m.k2 = m.n2 * m.inv;
    const double inv = m.inv, inv2 = m.inv2;
    const double gk1[7] = {-m.n1 * inv2, inv, -inv, 0, 0, 0, 0};
    const double gk2[7] = {-m.n2 * inv2, 0, 0, inv, -inv, 0, 0};
    // X = D0 D5 - D1 D2 - D3 D4 inv, Y = D1 D4 - D0 D6 - D3 D2 inv.
    m.X = D[0] * D[5] - D[1] * D[2] - D[3] * D[4] * inv;
    m.Y = D[1] * D[4] - D[0] * D[6] - D[3] * D[2] * inv;
    const double gX[7] = {
        D[5] + D[3] * D[4] * inv2, -D[2], -D[1], -D[4] * inv, -D[3] * inv, D[0], 0};
    const double gY[7] = {
        -D[6] + D[3] * D[2] * inv2, D[4], -D[3] * inv, -D[2] * inv, D[1], 0, -D[0]};
    const double r2 = m.X * m.X + m.Y * m.Y;
    m.tw = std::atan2(m.Y, m.X);
    m.tX = -m.Y / r2;
    m.tY = m.X / r2;
    for (int i = 0; i < 7; ++i) {
        m.gk1[i] = gk1[i];
        m.gk2[i] = gk2[i];
        m.gX[i] = gX[i];
        m.gY[i] = gY[i];
        m.gt[i] = m.tX * gX[i] + m.tY * gY[i];
    }
    return m;
}

/// bend_twist_of_dots with its gradient and Hessian in the seven dot products by hand, times
/// `scale`, from the dots' measures `m` (dot_measures(D)).
inline Jet<7> bend_twist_of_dots_derivatives(const double* D, const DotMeasures& m, double k10,
                                             double k20, double tw0, double lbar, double ei_out,
                                             double ei_in, double gj, double scale) {
    const double inv = m.inv, inv2 = m.inv2, inv3 = m.inv3, n1 = m.n1, n2 = m.n2;
    const double X = m.X, Y = m.Y, r2 = X * X + Y * Y, r4 = r2 * r2;
    const double tXX = 2 * X * Y / r4, tXY = (Y * Y - X * X) / r4, tYY = -2 * X * Y / r4;
    const double *gk1 = m.gk1, *gk2 = m.gk2, *gX = m.gX, *gY = m.gY, *gt = m.gt;
    const double d1 = m.k1 - k10, d2 = m.k2 - k20, dt = m.tw - tw0;
    const double c = scale / lbar; // E = c/2 (ei_out d1^2 + ei_in d2^2 + gj dt^2)
    const double a1 = c * ei_out, a2 = c * ei_in, a3 = c * gj;
    Jet<7> F;
    F.v = 0.5 * (a1 * d1 * d1 + a2 * d2 * d2 + a3 * dt * dt);
    for (int i = 0; i < 7; ++i)
        F.g[i] = a1 * d1 * gk1[i] + a2 * d2 * gk2[i] + a3 * dt * gt[i];
    // Gauss-Newton part: a (grad mu)(grad mu)^T per measure, and the twist's chain terms.
    for (int i = 0, t = 0; i < 7; ++i)
        for (int j = 0; j <= i; ++j, ++t)
            F.h[t] = a1 * gk1[i] * gk1[j] + a2 * gk2[i] * gk2[j] + a3 * gt[i] * gt[j] +
                     a3 * dt *
                         (tXX * gX[i] * gX[j] + tXY * (gX[i] * gY[j] + gY[i] * gX[j]) +
                          tYY * gY[i] * gY[j]);
    auto add = [&](int i, int j, double v) {
        if (i < j)
            std::swap(i, j);
        F.h[i * (i + 1) / 2 + j] += v;
    };
    // The measures' own second derivatives: kappa1 and kappa2 (rational in D0), X and Y.
    add(0, 0, a1 * d1 * 2 * n1 * inv3 + a2 * d2 * 2 * n2 * inv3);
    add(0, 1, -a1 * d1 * inv2);
    add(0, 2, a1 * d1 * inv2);
    add(0, 3, -a2 * d2 * inv2);
    add(0, 4, a2 * d2 * inv2);
    const double wX = a3 * dt * m.tX, wY = a3 * dt * m.tY;
    add(0, 0, wX * (-2 * D[3] * D[4] * inv3) + wY * (-2 * D[3] * D[2] * inv3));
    add(0, 3, wX * D[4] * inv2 + wY * D[2] * inv2);
    add(0, 4, wX * D[3] * inv2);
    add(0, 5, wX);
    add(1, 2, -wX);
    add(3, 4, -wX * inv);
    add(0, 2, wY * D[3] * inv2);
    add(0, 6, -wY);
    add(1, 4, wY);
    add(2, 3, -wY * inv);
    return F;
}

/// bend_twist_of_dots with its gradient and Hessian in the seven dot products by hand, times
/// `scale`: what the assembly uses; bend_twist_of_dots on jets is its tested reference.
inline Jet<7> bend_twist_of_dots_derivatives(const double* D, double k10, double k20, double tw0,
                                             double lbar, double ei_out, double ei_in, double gj,
                                             double scale) {
    return bend_twist_of_dots_derivatives(D, dot_measures(D), k10, k20, tw0, lbar, ei_out, ei_in,
                                          gj, scale);
}

/// The same with the rest state as four more variables, D[7..10] = (k10, k20, tw0, lbar) (where
/// a slide moves the rest state): the energy is quadratic in the rest measures' differences and
/// goes as 1/lbar, so their derivatives close by hand.
inline Jet<11> bend_twist_of_dots_rest_derivatives(const double* D, double ei_out, double ei_in,
                                                   double gj, double scale) {
    const double L = D[10];
    const DotMeasures m = dot_measures(D);
    const Jet<7> F7 =
        bend_twist_of_dots_derivatives(D, m, D[7], D[8], D[9], L, ei_out, ei_in, gj, scale);
    const double d[3] = {m.k1 - D[7], m.k2 - D[8], m.tw - D[9]};
    const double c = scale / L, a[3] = {c * ei_out, c * ei_in, c * gj};
    const double* gm[3] = {m.gk1, m.gk2, m.gt};
    Jet<11> F;
    F.v = F7.v;
    for (int i = 0; i < 7; ++i)
        F.g[i] = F7.g[i];
    for (int t = 0; t < 28; ++t)
        F.h[t] = F7.h[t];
    auto h = [&](int i, int j) -> double& { return F.h[i * (i + 1) / 2 + j]; }; // i >= j
    for (int r = 0; r < 3; ++r) {
        F.g[7 + r] = -a[r] * d[r];
        for (int i = 0; i < 7; ++i)
            h(7 + r, i) = -a[r] * gm[r][i];
        for (int q = 0; q < r; ++q)
            h(7 + r, 7 + q) = 0;
        h(7 + r, 7 + r) = a[r];
    }
    // 1/lbar: dE/dL = -E/L, d2E/dL2 = 2E/L^2, the mixed ones -(dE/dx)/L.
    F.g[10] = -F.v / L;
    for (int i = 0; i < 10; ++i)
        h(10, i) = -F.g[i] / L;
    h(10, 10) = 2 * F.v / (L * L);
    return F;
}

/// The direction angle of a plane vector e (inputs ix, iy): closed-form gradient and Hessian.
inline Partial angle_partial(double ex, double ey, int ix, int iy) {
    const double r2 = ex * ex + ey * ey, r4 = r2 * r2;
    Partial p;
    p.v = std::atan2(ey, ex);
    p.n = 2;
    p.idx[0] = ix;
    p.idx[1] = iy;
    p.g[0] = -ey / r2;
    p.g[1] = ex / r2;
    p.h[0] = 2 * ex * ey / r4;
    p.h[1] = (ey * ey - ex * ex) / r4;
    p.h[2] = -2 * ex * ey / r4;
    return p;
}

/// The length of an edge vector e (inputs idx[0..N)): t = e/l, Hessian (I - t t^T)/l.
template <int N> Partial length_partial(const double* e, const int* idx) {
    double l2 = 0;
    for (int i = 0; i < N; ++i)
        l2 += e[i] * e[i];
    const double l = std::sqrt(l2);
    Partial p;
    p.v = l;
    p.n = N;
    for (int i = 0, t = 0; i < N; ++i) {
        p.idx[i] = idx[i];
        p.g[i] = e[i] / l;
        for (int j = 0; j <= i; ++j, ++t)
            p.h[t] = ((i == j ? 1.0 : 0.0) - e[i] * e[j] / l2) / l;
    }
    return p;
}

/// A point of a strand's planar rest curve c(m) with its first two derivatives in the material
/// coordinate m.
struct RestPoint {
    double p[2], d1[2], d2[2];
};

/// The length and direction angle of the rest edge c(m_j) - c(m_i) as jets over the material
/// coordinates, variables i and j (distinct) of N: the edge's closed forms in its two components
/// (length_partial, angle_partial) chained with dE/dm_j = c'(m_j), dE/dm_i = -c'(m_i) and the
/// second derivatives c''.
template <int N>
void rest_edge_jets(const RestPoint& a, int i, const RestPoint& b, int j, Jet<N>& len,
                    Jet<N>& angle) {
    // The edge's length and angle in its components E (gradient, lower-triangle Hessian).
    const double e[2] = {b.p[0] - a.p[0], b.p[1] - a.p[1]};
    const int comps[2] = {0, 1};
    const Partial L = length_partial<2>(e, comps), T = angle_partial(e[0], e[1], 0, 1);
    const double Ei[2] = {-a.d1[0], -a.d1[1]}, Ej[2] = {b.d1[0], b.d1[1]};
    const double Eii[2] = {-a.d2[0], -a.d2[1]}, Ejj[2] = {b.d2[0], b.d2[1]};
    const int hi = std::max(i, j), lo = std::min(i, j);
    auto fill = [&](Jet<N>& r, double v, const double* G, const double* H) {
        auto dot = [](const double* u, const double* w) { return u[0] * w[0] + u[1] * w[1]; };
        auto form = [&](const double* u, const double* w) {
            return H[0] * u[0] * w[0] + H[1] * (u[1] * w[0] + u[0] * w[1]) + H[2] * u[1] * w[1];
        };
        r = Jet<N>(v);
        r.g[i] = dot(G, Ei);
        r.g[j] = dot(G, Ej);
        r.h[i * (i + 1) / 2 + i] = dot(G, Eii) + form(Ei, Ei);
        r.h[j * (j + 1) / 2 + j] = dot(G, Ejj) + form(Ej, Ej);
        r.h[hi * (hi + 1) / 2 + lo] = form(Ei, Ej);
    };
    fill(len, L.v, L.g, L.h);
    fill(angle, T.v, T.g, T.h);
}

} // namespace pdw::sim

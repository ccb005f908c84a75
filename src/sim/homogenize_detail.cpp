#include "sim/homogenize_detail.hpp"

#include <cmath>

namespace pdw::sim::detail {

void basis_map(double theta, double T[3][3]) {
    double c = std::cos(theta), s = std::sin(theta);
    // exx = e c^2 + a s^2 - 2 b s c; eyy = e s^2 + a c^2 + 2 b s c;
    // exy = (e - a) s c + b (c^2 - s^2)
    double m[3][3] = {
        {c * c, s * s, -2 * s * c}, {s * s, c * c, 2 * s * c}, {s * c, -s * c, c * c - s * s}};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            T[i][j] = m[i][j];
}

// H = h0 d d^T + h1 n n^T + h2 (d n^T + n d^T) (uniaxial stress), without n d^T (long strip)
// or without d n^T (the authors').
std::array<double, 4> macro_matrix(double theta, const double* h, ModelOptions::MacroKinematics k) {
    using K = ModelOptions::MacroKinematics;
    const double dn = k == K::Authors ? 0 : 1, nd = k == K::LongStrip ? 0 : 1;
    double c = std::cos(theta), s = std::sin(theta);
    double d[2] = {c, s}, n[2] = {-s, c};
    std::array<double, 4> H{};
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
            H[2 * i + j] = h[0] * d[i] * d[j] + h[1] * n[i] * n[j] +
                           h[2] * (dn * d[i] * n[j] + nd * n[i] * d[j]);
    return H;
}

// Sets the macro DoFs (in the basis of theta) and moves every node affinely with the change of
// H about the pinned node, so no edge next to a periodic image is suddenly stretched.
void set_macro(RodNetwork& net, double theta_old, double theta, const double* h_new) {
    auto& q = net.state();
    int m0 = net.dof_macro();
    auto Ho = macro_matrix(theta_old, &q[m0], net.options().macro);
    auto Hn = macro_matrix(theta, h_new, net.options().macro);
    double x0 = q[0], y0 = q[1];
    for (std::size_t i = 0; i < net.nodes().size(); ++i) {
        double dx = q[3 * i] - x0, dy = q[3 * i + 1] - y0;
        // Map back through (I + Ho)^-1, then forward with (I + Hn).
        double a = 1 + Ho[0], b = Ho[1], c = Ho[2], d = 1 + Ho[3], det = a * d - b * c;
        double rx = (d * dx - b * dy) / det, ry = (-c * dx + a * dy) / det;
        q[3 * i] = x0 + (1 + Hn[0]) * rx + Hn[1] * ry;
        q[3 * i + 1] = y0 + Hn[2] * rx + (1 + Hn[3]) * ry;
    }
    net.set_macro_direction(theta);
    for (int k = 0; k < 3; ++k)
        q[m0 + k] = h_new[k];
}

std::vector<char> cell_free_mask(const RodNetwork& net, bool planar, bool macro_free_all) {
    std::vector<char> free(net.dof_count(), 1);
    // Pin the first node against rigid translation.
    for (int c = 0; c < 3; ++c)
        free[c] = 0;
    for (std::size_t i = 0; i < free.size(); ++i) {
        DofKind k = net.kind(i);
        if (planar && (k == DofKind::Z || k == DofKind::Twist || k == DofKind::JointX ||
                       k == DofKind::JointY))
            free[i] = 0;
    }
    if (!macro_free_all)
        free[net.dof_macro()] = 0; // the applied strain e along d
    return free;
}

} // namespace pdw::sim::detail

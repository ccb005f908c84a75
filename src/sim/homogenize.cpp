#include "sim/homogenize.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "design/strand_graph.hpp"
#include "sim/build.hpp"
#include "sim/cholmod_solver.hpp"
#include "sim/network.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <tuple>

namespace pdw::sim {

PeriodicModel::PeriodicModel() = default;
PeriodicModel::~PeriodicModel() = default;
PeriodicModel::PeriodicModel(PeriodicModel&&) noexcept = default;

std::string UnitCell::description() const {
    return std::to_string(columns) + " x " + std::to_string(rows) + " " + kind + " cell" +
           (columns * rows > 1 ? "s" : "") + ", " + format_fixed(norm(a1), 2) + " x " +
           format_fixed(norm(a2), 2) + " mm";
}

double HomogenizationResult::e_min() const {
    double m = 1e300;
    for (const auto& s : samples)
        m = std::min(m, s.e_n_per_mm);
    return m;
}
double HomogenizationResult::e_max() const {
    double m = -1e300;
    for (const auto& s : samples)
        m = std::max(m, s.e_n_per_mm);
    return m;
}
double HomogenizationResult::theta_of_e_min() const {
    auto it = std::min_element(samples.begin(), samples.end(),
                               [](auto& a, auto& b) { return a.e_n_per_mm < b.e_n_per_mm; });
    return it == samples.end() ? 0 : it->theta_deg;
}
double HomogenizationResult::theta_of_e_max() const {
    auto it = std::max_element(samples.begin(), samples.end(),
                               [](auto& a, auto& b) { return a.e_n_per_mm < b.e_n_per_mm; });
    return it == samples.end() ? 0 : it->theta_deg;
}

namespace {

bool same_spec(const design::ConnectionSpec& a, const design::ConnectionSpec& b) {
    if (a.type != b.type || a.slider.has_value() != b.slider.has_value())
        return false;
    return !a.slider || (a.slider->kind == b.slider->kind && a.slider->name == b.slider->name);
}

bool same_entry(const std::vector<design::ConnectionSpec>& a,
                const std::vector<design::ConnectionSpec>& b) {
    if (a.size() != b.size())
        return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!same_spec(a[i], b[i]))
            return false;
    return true;
}

// The generated patch: 2 tiles + 1 cells per side (masters in cells [1, tiles + 1)), so every
// walk from a master to its periodic image one domain further stays inside.
design::Design patch_design(const design::Design& d, const UnitCell& cell, int tiles) {
    design::Design p = d;
    p.overrides.clear();
    p.simulation.reset();
    design::Pattern& pat = p.patterns[cell.pattern];
    int n = 2 * tiles + 1;
    if (auto* g = std::get_if<design::GridPattern>(&pat.shape)) {
        g->columns = cell.columns * n;
        g->rows = cell.rows * n;
        g->overhang_mm = std::max(g->pitch_x_mm, g->pitch_y_mm);
    } else if (auto* q = std::get_if<design::SquaresPattern>(&pat.shape)) {
        q->columns = cell.columns * n + 1;
        q->rows = cell.rows * n + 1;
    } else if (auto* c = std::get_if<design::CirclesPattern>(&pat.shape)) {
        c->columns = cell.columns * n + 1;
        c->rows = cell.rows * n + 1;
    }
    return p;
}

int floor_mod(int a, int m) {
    int r = a % m;
    return r < 0 ? r + m : r;
}

} // namespace

std::optional<UnitCell> find_unit_cell(const design::Design& d, std::string* why) {
    auto fail = [&](const std::string& w) -> std::optional<UnitCell> {
        if (why)
            *why = w;
        return std::nullopt;
    };
    if (d.patterns.size() != 1)
        return fail("the design has " + std::to_string(d.patterns.size()) +
                    " patterns; homogenisation needs one periodic pattern");
    if (!d.overrides.empty())
        return fail("per-crossing overrides break the periodicity");
    if (d.connections.cell)
        return fail("a design-level \"cell\" assignment: give it in the pattern's connections");
    const design::Pattern& p = d.patterns[0];
    UnitCell cell;
    cell.pattern = 0;
    double px = 0, py = 0;
    if (auto* g = std::get_if<design::GridPattern>(&p.shape)) {
        if (g->rows < 1 || g->columns < 1)
            return fail("a grid with strands in one direction only has no crossings");
        cell.kind = "grid";
        px = g->pitch_x_mm;
        py = g->pitch_y_mm;
    } else if (auto* q = std::get_if<design::SquaresPattern>(&p.shape)) {
        if (!q->interleaved)
            return fail("squares that are not interleaved do not cross");
        cell.kind = "squares";
        px = py = 2 * q->side_mm * (1 - q->overlap);
    } else if (auto* c = std::get_if<design::CirclesPattern>(&p.shape)) {
        cell.kind = "circles";
        px = py = c->radius_mm * (2 - c->overlap);
    } else {
        return fail("a curve is not a periodic pattern");
    }
    // The smallest period of the connection assignment.
    if (p.connections.cell) {
        const auto& a = *p.connections.cell;
        auto periodic = [&](int cx, int cy) {
            for (int j = 0; j < a.rows; ++j)
                for (int i = 0; i < a.columns; ++i)
                    if (!same_entry(a.types[j][i], a.types[j % cy][i % cx]))
                        return false;
            return true;
        };
        cell.columns = a.columns;
        cell.rows = a.rows;
        for (int cy = 1; cy <= a.rows; ++cy)
            for (int cx = 1; cx <= a.columns; ++cx)
                if (a.columns % cx == 0 && a.rows % cy == 0 && periodic(cx, cy) &&
                    cx * cy < cell.columns * cell.rows) {
                    cell.columns = cx;
                    cell.rows = cy;
                }
    }
    double rot = p.rotation_deg * PI / 180;
    cell.a1 = rotated({px * cell.columns, 0}, rot);
    cell.a2 = rotated({0, py * cell.rows}, rot);
    return cell;
}

PeriodicModel build_periodic_model(const design::Design& d, const UnitCell& cell,
                                   const Section& section, const ModelOptions& options, int tiles) {
    PeriodicModel pm;
    pm.cell = cell;
    design::Design patch = patch_design(d, cell, tiles);
    pm.graph = std::make_unique<design::StrandGraph>(design::build_strand_graph(patch));
    const design::StrandGraph& g = *pm.graph;
    auto net = std::make_unique<RodNetwork>(g, section, options);
    const auto& X = g.crossings;
    const int mx = cell.columns * tiles, my = cell.rows * tiles;
    auto not_periodic = [&](const std::string& what) {
        return InputError(d.file, d.patterns[cell.pattern].json_path,
                          "cannot build the periodic cell (" + cell.description() + "): " + what);
    };
    // Masters: the crossings of the middle tiles, keyed by lattice index modulo the domain.
    std::map<std::tuple<int, int, int>, int> master_at;
    for (std::size_t c = 0; c < X.size(); ++c) {
        const auto& L = X[c].lattice;
        if (!L.valid)
            throw not_periodic("crossing " + std::to_string(X[c].id) + " has no lattice index");
        if (L.i >= cell.columns && L.i < cell.columns + mx && L.j >= cell.rows &&
            L.j < cell.rows + my)
            master_at[{floor_mod(L.i, mx), floor_mod(L.j, my), L.local}] = static_cast<int>(c);
    }
    std::vector<int> master_of(X.size(), -1);
    std::vector<Vec2> shift_of(X.size());
    Vec2 A1 = tiles * cell.a1, A2 = tiles * cell.a2;
    double det = cross(A1, A2);
    for (std::size_t c = 0; c < X.size(); ++c) {
        const auto& L = X[c].lattice;
        auto it = master_at.find({floor_mod(L.i, mx), floor_mod(L.j, my), L.local});
        if (it == master_at.end())
            continue;
        int m = it->second;
        Vec2 sh = X[c].pos - X[m].pos;
        double u = cross(sh, A2) / det, v = cross(A1, sh) / det;
        if (std::abs(u - std::round(u)) > 1e-6 || std::abs(v - std::round(v)) > 1e-6)
            throw not_periodic("crossing " + std::to_string(X[c].id) +
                               " is not a lattice translate of its master");
        if (X[c].type != X[m].type)
            throw not_periodic("the connection types do not repeat with the cell");
        master_of[c] = m;
        shift_of[c] = std::round(u) * A1 + std::round(v) * A2;
    }
    // Nodes, joints and slides of the masters.
    std::vector<int> node_of(X.size(), -1), joint_of(X.size(), -1), slide_of(X.size(), -1);
    std::vector<std::array<double, 2>> cs(X.size());
    for (std::size_t c = 0; c < X.size(); ++c) {
        cs[c] = {X[c].s[0], X[c].s[1]};
        net->refine_crossing(X[c].strand[0], X[c].strand[1], cs[c][0], cs[c][1]);
    }
    for (const auto& [key, m] : master_at) {
        Node nd;
        nd.crossing = m;
        nd.rest = net->rest_point(X[m].strand[0], cs[m][0]);
        node_of[m] = net->add_node(nd);
        if (X[m].type == design::ConnectionType::Fused)
            joint_of[m] = net->add_joint(node_of[m], m);
        else {
            Slide sl;
            sl.crossing = m;
            sl.node = node_of[m];
            sl.s = cs[m][X[m].slider];
            slide_of[m] = net->add_slide(sl);
        }
    }
    auto tangent = [&](int strand, double s) { return g.strands[strand].tangent_at(s); };
    // Which side of master m the strand through crossing c at side k is (same tangent).
    auto side_at_master = [&](int c, int k) {
        int m = master_of[c];
        Vec2 t = tangent(X[c].strand[k], X[c].s[k]);
        for (int sm = 0; sm < 2; ++sm)
            if (dot(t, tangent(X[m].strand[sm], X[m].s[sm])) > 0.999)
                return sm;
        return -1;
    };
    std::map<std::pair<int, int>, bool> covered;
    for (const auto& [key, A] : master_at)
        for (int k = 0; k < 2; ++k) {
            if (covered[{A, k}])
                continue;
            int S = X[A].strand[k];
            const auto& along = g.along[S];
            std::size_t pos = 0;
            while (pos < along.size() && !(along[pos].first == A && along[pos].second == k))
                ++pos;
            const bool closed = g.strands[S].closed;
            const double L = g.strands[S].length;
            std::vector<Anchor> anchors;
            double wrap = 0;
            for (std::size_t step = 0;; ++step) {
                std::size_t idx = pos + step;
                if (idx >= along.size()) {
                    if (!closed)
                        throw not_periodic("strand " + g.strands[S].id +
                                           " leaves the generated patch before it repeats");
                    if (idx % along.size() == 0)
                        wrap = static_cast<double>(idx / along.size()) * L;
                    idx %= along.size();
                }
                if (step > 4 * along.size() + 4)
                    throw not_periodic("strand " + g.strands[S].id + " does not repeat");
                auto [c, side] = along[idx];
                int m = master_of[c];
                if (m < 0)
                    throw not_periodic("crossing " + std::to_string(X[c].id) +
                                       " has no counterpart in the cell");
                int sm = side_at_master(c, side);
                if (sm < 0)
                    throw not_periodic("strand directions do not repeat at crossing " +
                                       std::to_string(X[c].id));
                Anchor a;
                a.node = node_of[m];
                a.shift = shift_of[c];
                a.s = cs[c][side] + wrap;
                a.joint = joint_of[m];
                a.slide = X[m].type == design::ConnectionType::Sliding && X[m].slider == sm
                              ? slide_of[m]
                              : -1;
                bool closes = step > 0 && m == A && sm == k;
                anchors.push_back(a);
                if (closes)
                    break;
                covered[{m, sm}] = true;
            }
            covered[{A, k}] = true;
            const Anchor& last = anchors.back();
            add_rod_from_anchors(*net, S, anchors, true, last.shift, last.s - anchors.front().s);
        }
    PeriodicCell pc{A1, A2};
    net->enable_macro(pc);
    net->finalize();
    pm.network = std::move(net);
    return pm;
}

namespace {

// Macro strain in the fixed basis (exx, eyy, exy) from (e, a, b) in the basis (d, n) of theta.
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

// E and nu from the condensed 3x3 cell stiffness C (energy per cell, fixed basis).
DirectionSample sample_from_tangent(const double C[3][3], double theta, double area) {
    double T[3][3];
    basis_map(theta, T);
    double M[3][3] = {};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l)
                    M[i][j] += T[k][i] * C[k][l] * T[l][j];
    // Minimise over (a, b) with e = 1.
    double f11 = M[1][1], f12 = M[1][2], f22 = M[2][2];
    double det = f11 * f22 - f12 * f12;
    double tr = f11 + f22;
    if (std::abs(det) < 1e-14 * tr * tr + 1e-300) { // regularise a singular free block
        f11 += 1e-12 * tr + 1e-300;
        f22 += 1e-12 * tr + 1e-300;
        det = f11 * f22 - f12 * f12;
    }
    double a = -(f22 * M[1][0] - f12 * M[2][0]) / det;
    double b = -(-f12 * M[1][0] + f11 * M[2][0]) / det;
    double k = M[0][0] + M[0][1] * a + M[0][2] * b;
    DirectionSample s;
    s.theta_deg = theta * 180 / PI;
    s.e_n_per_mm = k / area;
    s.nu = -a;
    return s;
}

// The in-plane macro displacement gradient H = h0 d d^T + h1 n n^T + h2 (d n^T + n d^T).
std::array<double, 4> macro_matrix(double theta, const double* h) {
    double c = std::cos(theta), s = std::sin(theta);
    double d[2] = {c, s}, n[2] = {-s, c};
    std::array<double, 4> H{};
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
            H[2 * i + j] =
                h[0] * d[i] * d[j] + h[1] * n[i] * n[j] + h[2] * (d[i] * n[j] + n[i] * d[j]);
    return H;
}

// Sets the macro DoFs (in the basis of theta) and moves every node affinely with the change of
// H about the pinned node, so no edge next to a periodic image is suddenly stretched.
void set_macro(RodNetwork& net, double theta_old, double theta, const double* h_new) {
    auto& q = net.state();
    int m0 = net.dof_macro();
    auto Ho = macro_matrix(theta_old, &q[m0]);
    auto Hn = macro_matrix(theta, h_new);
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

} // namespace

HomogenizationResult homogenize(const design::Design& d, const Section& section,
                                const HomogenizationOptions& o) {
    auto t0 = std::chrono::steady_clock::now();
    std::string why;
    auto cell = find_unit_cell(d, &why);
    if (!cell)
        throw InputError(d.file, "/patterns",
                         "not periodic: " + why +
                             " (homogenisation needs a single grid, squares or circles pattern)");
    HomogenizationResult res;
    res.cell = *cell;
    res.strain = o.strain;
    ModelOptions mo = o.model;
    mo.max_edge_mm = o.max_edge_mm;
    PeriodicModel pm = build_periodic_model(d, *cell, section, mo, o.tiles);
    RodNetwork& net = *pm.network;
    const double area = net.cell().area();
    res.cell_area_mm2 = area;
    res.dofs = net.dof_count();
    res.model_reason = "in-plane macro strain";
    std::vector<double> thetas;
    if (o.thetas_deg.empty())
        for (int k = 0, nd = std::max(1, o.directions); k < nd; ++k)
            thetas.push_back(PI * k / nd);
    else
        for (double t : o.thetas_deg)
            thetas.push_back(t * PI / 180);
    const int nd = static_cast<int>(thetas.size());

    if (o.strain == 0) {
        // Tangent: condense the rest-state Hessian onto the three macro DoFs.
        net.set_free(cell_free_mask(net, true, true));
        res.free_dofs = net.size();
        std::vector<double> g, h;
        net.derivatives(g, h);
        const SparsePattern& P = net.pattern();
        const std::size_t n = P.n, nq = n - 3;
        SparsePattern Q;
        Q.n = nq;
        Q.col_start.assign(P.col_start.begin(), P.col_start.begin() + nq + 1);
        Q.row.assign(P.row.begin(), P.row.begin() + Q.col_start[nq]);
        std::vector<double> hq(h.begin(), h.begin() + Q.col_start[nq]);
        SparseCholesky chol;
        chol.analyze(Q);
        std::vector<double> shift, scale;
        net.scale(scale);
        scale.resize(nq);
        bool ok = chol.factorize(hq, shift);
        for (double mu = 1e-12; !ok && mu < 1e-2; mu *= 10) {
            shift.assign(nq, 0.0);
            for (std::size_t i = 0; i < nq; ++i)
                shift[i] = mu * scale[i];
            ok = chol.factorize(hq, shift);
        }
        if (!ok) {
            res.converged = false;
            res.reason = "the cell's stiffness matrix is not positive semi-definite";
            return res;
        }
        double K[3][3] = {};
        std::vector<std::vector<double>> B(3, std::vector<double>(nq, 0.0));
        for (int a = 0; a < 3; ++a) {
            std::size_t col = nq + a;
            for (int k = P.col_start[col]; k < P.col_start[col + 1]; ++k) {
                std::size_t r = static_cast<std::size_t>(P.row[k]);
                if (r < nq)
                    B[a][r] = h[k];
                else {
                    K[r - nq][a] = h[k];
                    K[a][r - nq] = h[k];
                }
            }
        }
        double C[3][3];
        for (int a = 0; a < 3; ++a) {
            std::vector<double> x;
            chol.solve(B[a], x);
            for (int b = 0; b < 3; ++b) {
                double dotv = 0;
                for (std::size_t i = 0; i < nq; ++i)
                    dotv += B[b][i] * x[i];
                C[b][a] = K[b][a] - dotv;
            }
        }
        for (double theta : thetas)
            res.samples.push_back(sample_from_tangent(C, theta, area));
    } else {
        // Finite strain: Newton per direction, warm-started from the neighbouring direction.
        net.set_free(cell_free_mask(net, true, false));
        res.free_dofs = net.size();
        NewtonSolver solver;
        NewtonOptions no = o.newton;
        no.force_tolerance_n = 1e-9 * section.ea();
        auto rest = net.snapshot();
        int steps = o.strain_steps > 0
                        ? o.strain_steps
                        : std::max(1, static_cast<int>(std::ceil(std::abs(o.strain) / 0.02)));
        // From rest to the target strain along theta: one step from the affine guess, else in
        // load steps of at most 2 % strain.
        auto load_path = [&](double theta) {
            NewtonReport last;
            int iters = 0;
            for (int attempt = 0; attempt < 2; ++attempt) {
                int nsteps = attempt == 0 ? 1 : steps;
                net.restore(rest);
                net.set_macro_direction(theta);
                iters = 0;
                for (int k = 1; k <= nsteps; ++k) {
                    const double* q = &net.state()[net.dof_macro()];
                    double h[3] = {o.strain * k / nsteps, q[1], q[2]};
                    set_macro(net, theta, theta, h);
                    last = solver.solve(net, no);
                    iters += last.iterations;
                    if (!last.converged)
                        break;
                }
                if (last.converged || nsteps == steps)
                    break;
            }
            last.iterations = iters;
            return last;
        };
        double prev_theta = 0;
        bool have_prev = false;
        for (int k = 0; k < nd; ++k) {
            double theta = thetas[k];
            NewtonReport rep;
            if (have_prev) {
                // Re-express the macro strain in the new basis, then solve at the target.
                auto& q = net.state();
                int m0 = net.dof_macro();
                double Tp[3][3], Tn[3][3];
                basis_map(prev_theta, Tp);
                basis_map(theta, Tn);
                double fixed[3] = {0, 0, 0};
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j)
                        fixed[i] += Tp[i][j] * q[m0 + j];
                // Solve Tn h = fixed for h (3x3, Cramer).
                auto det3 = [](double M[3][3]) {
                    return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                           M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                           M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
                };
                double dt = det3(Tn), hnew[3];
                for (int c = 0; c < 3; ++c) {
                    double M[3][3];
                    for (int i = 0; i < 3; ++i)
                        for (int j = 0; j < 3; ++j)
                            M[i][j] = j == c ? fixed[i] : Tn[i][j];
                    hnew[c] = det3(M) / dt;
                }
                hnew[0] = o.strain;
                set_macro(net, prev_theta, theta, hnew);
                auto snap = net.snapshot();
                rep = solver.solve(net, no);
                if (!rep.converged) {
                    net.restore(snap);
                    rep = load_path(theta);
                }
            } else {
                rep = load_path(theta);
            }
            DirectionSample s;
            s.theta_deg = theta * 180 / PI;
            s.converged = rep.converged;
            s.iterations = rep.iterations;
            if (rep.converged) {
                s.e_n_per_mm = net.partial_derivative(net.dof_macro()) / (o.strain * area);
                s.nu = -net.state()[net.dof_macro() + 1] / o.strain;
                prev_theta = theta;
                have_prev = true;
            } else {
                res.converged = false;
                res.reason =
                    "no equilibrium at " + format_fixed(s.theta_deg, 1) + " deg: " + rep.reason;
                have_prev = false;
            }
            res.samples.push_back(s);
            if (o.progress)
                o.progress(k + 1, nd);
        }
    }
    double emax = res.e_max();
    for (const auto& s : res.samples)
        if (s.converged && s.e_n_per_mm < 1e-3 * emax)
            res.mechanisms_deg.push_back(s.theta_deg);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

} // namespace pdw::sim

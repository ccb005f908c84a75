#include "sim/homogenize.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "design/patterns.hpp"
#include "design/strand_graph.hpp"
#include "sim/build.hpp"
#include "sim/homogenize_detail.hpp"
#include "sim/linear_solver.hpp"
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

int HomogenizationResult::converged_count() const {
    int n = 0;
    for (const auto& smp : samples)
        n += smp.converged ? 1 : 0;
    return n;
}
namespace {
const DirectionSample* extreme(const std::vector<DirectionSample>& samples, bool largest) {
    const DirectionSample* best = nullptr;
    for (const auto& smp : samples)
        if (smp.converged && (!best || (largest ? smp.e_n_per_mm > best->e_n_per_mm
                                                : smp.e_n_per_mm < best->e_n_per_mm)))
            best = &smp;
    return best;
}
} // namespace
double HomogenizationResult::e_min() const {
    const auto* m = extreme(samples, false);
    return m ? m->e_n_per_mm : 0;
}
double HomogenizationResult::e_max() const {
    const auto* m = extreme(samples, true);
    return m ? m->e_n_per_mm : 0;
}
double HomogenizationResult::theta_of_e_min() const {
    const auto* m = extreme(samples, false);
    return m ? m->theta_deg : 0;
}
double HomogenizationResult::theta_of_e_max() const {
    const auto* m = extreme(samples, true);
    return m ? m->theta_deg : 0;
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
    const int n = 2 * tiles + 1;
    design::resize_to_lattice(p.patterns[cell.pattern], cell.columns * n, cell.rows * n);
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
    std::string not_lattice;
    const auto lattice = design::pattern_lattice(p, &not_lattice);
    if (!lattice)
        return fail(not_lattice);
    cell.kind = lattice->kind;
    const double px = lattice->pitch_x_mm, py = lattice->pitch_y_mm;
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
    pm.graph =
        std::make_unique<design::StrandGraph>(design::build_strand_graph(patch, options.graph));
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
    for (std::size_t c = 0; c < X.size(); ++c) {
        const auto& L = X[c].lattice;
        auto it = master_at.find({floor_mod(L.i, mx), floor_mod(L.j, my), L.local});
        if (it == master_at.end())
            continue;
        int m = it->second;
        Vec2 sh = X[c].pos - X[m].pos;
        const Vec2 uv = lattice_coordinates(sh, A1, A2);
        if (std::abs(uv.x - std::round(uv.x)) > 1e-6 || std::abs(uv.y - std::round(uv.y)) > 1e-6)
            throw not_periodic("crossing " + std::to_string(X[c].id) +
                               " is not a lattice translate of its master");
        if (X[c].type != X[m].type)
            throw not_periodic("the connection types do not repeat with the cell");
        master_of[c] = m;
        shift_of[c] = std::round(uv.x) * A1 + std::round(uv.y) * A2;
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

// E and nu from the condensed 3x3 cell stiffness C (energy per cell, fixed basis).
DirectionSample sample_from_tangent(const double C[3][3], double theta, double area) {
    double T[3][3];
    detail::basis_map(theta, T);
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

} // namespace

DirectionSample tangent_sample(const std::array<double, 9>& t, double area, double theta_deg) {
    double C[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            C[i][j] = t[static_cast<std::size_t>(3 * i + j)];
    DirectionSample s = sample_from_tangent(C, theta_deg * PI / 180, area);
    s.theta_deg = theta_deg;
    return s;
}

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
    res.tiles = o.tiles;
    res.strain = o.strain;
    ModelOptions mo = o.model;
    mo.max_edge_mm = o.max_edge_mm;
    mo.min_edges_per_link = std::max(mo.min_edges_per_link, o.min_edges_per_link);
    // At small strain the macro kinematics give the same material (the energy depends on the
    // symmetric part of G only); the tangent's condensation is written for the symmetric one.
    if (o.strain == 0)
        mo.macro = ModelOptions::MacroKinematics::UniaxialStress;
    res.kinematics = mo.macro;
    PeriodicModel pm = build_periodic_model(d, *cell, section, mo, o.tiles);
    RodNetwork& net = *pm.network;
    const double area = net.cell().area();
    res.cell_area_mm2 = area;
    res.dofs = net.dof_count();
    res.joints = net.joints().size();
    res.slides = net.slides().size();
    res.model_reason = "in-plane macro strain";
    std::vector<double> thetas;
    const bool extra = o.thetas_deg.empty() && o.lattice_directions;
    if (o.thetas_deg.empty()) {
        for (int k = 0, nd = std::max(1, o.directions); k < nd; ++k)
            thetas.push_back(PI * k / nd);
        // The strand and lattice directions of the cell: where a sliding weave's only stiffness
        // lies (a grid rotated by 30 degrees is stiff along 30 and 120 degrees only).
        if (extra) {
            for (Vec2 a : {cell->a1, cell->a2, cell->a1 + cell->a2, cell->a1 - cell->a2}) {
                double t = std::atan2(a.y, a.x);
                t = t - PI * std::floor(t / PI);
                if (t >= PI - 1e-12)
                    t = 0;
                thetas.push_back(t);
            }
            std::sort(thetas.begin(), thetas.end());
            thetas.erase(std::unique(thetas.begin(), thetas.end(),
                                     [](double x, double y) { return std::abs(x - y) < 1e-9; }),
                         thetas.end());
        }
    } else {
        for (double t : o.thetas_deg)
            thetas.push_back(t * PI / 180);
    }

    if (o.strain == 0) {
        // Tangent: condense the rest-state Hessian onto the three macro DoFs.
        net.set_free(detail::cell_free_mask(net, true, true));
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
        SparseSolver chol(o.newton.linear_solver);
        chol.analyze(Q);
        std::vector<double> shift, scale;
        net.scale(scale);
        scale.resize(nq);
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
        // The condensation K - B^T H^-1 B, with the smallest shift (relative to the lumped
        // scale) at which H factorises and every solve succeeds (neutral modes: rigid motions
        // of the cell, free mechanisms).
        std::vector<std::vector<double>> X(3);
        bool ok = false;
        for (double mu = 0; !ok && mu < 1e-2; mu = mu == 0 ? 1e-12 : mu * 10) {
            shift.assign(mu > 0 ? nq : 0, 0.0);
            for (std::size_t i = 0; i < shift.size(); ++i)
                shift[i] = mu * scale[i];
            ok = chol.factorize(hq, shift);
            for (int a = 0; a < 3 && ok; ++a)
                ok = chol.solve(B[a], X[a]);
        }
        if (!ok) {
            res.converged = false;
            res.reason = "the cell's stiffness matrix is not positive semi-definite";
            return res;
        }
        double C[3][3];
        for (int a = 0; a < 3; ++a) {
            const std::vector<double>& x = X[a];
            for (int b = 0; b < 3; ++b) {
                double dotv = 0;
                for (std::size_t i = 0; i < nq; ++i)
                    dotv += B[b][i] * x[i];
                C[b][a] = K[b][a] - dotv;
            }
        }
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                res.tangent[static_cast<std::size_t>(3 * i + j)] = C[i][j];
        res.has_tangent = true;
        for (double theta : thetas)
            res.samples.push_back(sample_from_tangent(C, theta, area));
        res.model_reason = "small strain: the flat rest state is stable and its in-plane and "
                           "out-of-plane responses decouple, so the planar tangent is exact";
        if (extra) {
            // The true maxima: golden-section search between the neighbours of every sampled
            // local maximum (the tangent costs nothing per direction).
            const std::size_t ns = res.samples.size();
            std::vector<DirectionSample> refined;
            for (std::size_t k = 0; k < ns && ns >= 3; ++k) {
                const auto& prev = res.samples[(k + ns - 1) % ns];
                const auto& next = res.samples[(k + 1) % ns];
                const auto& here = res.samples[k];
                if (here.e_n_per_mm < prev.e_n_per_mm || here.e_n_per_mm < next.e_n_per_mm)
                    continue;
                double lo = prev.theta_deg * PI / 180, hi = next.theta_deg * PI / 180;
                if (k == 0)
                    lo -= PI;
                if (k == ns - 1)
                    hi += PI;
                const double gr = (std::sqrt(5.0) - 1) / 2;
                double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
                auto e_at = [&](double t) { return sample_from_tangent(C, t, area).e_n_per_mm; };
                double f1 = e_at(x1), f2 = e_at(x2);
                for (int it = 0; it < 60 && hi - lo > 1e-10; ++it) {
                    if (f1 > f2) {
                        hi = x2;
                        x2 = x1;
                        f2 = f1;
                        x1 = hi - gr * (hi - lo);
                        f1 = e_at(x1);
                    } else {
                        lo = x1;
                        x1 = x2;
                        f1 = f2;
                        x2 = lo + gr * (hi - lo);
                        f2 = e_at(x2);
                    }
                }
                double t = (lo + hi) / 2;
                t -= PI * std::floor(t / PI);
                DirectionSample best = sample_from_tangent(C, t, area);
                if (best.e_n_per_mm > here.e_n_per_mm * (1 + 1e-9))
                    refined.push_back(best);
            }
            for (const auto& r : refined)
                res.samples.push_back(r);
            std::sort(res.samples.begin(), res.samples.end(),
                      [](const auto& a, const auto& b) { return a.theta_deg < b.theta_deg; });
        }
    } else {
        detail::finite_strain(d, *cell, section, mo, pm, thetas, o, res);
    }
    double emax = res.e_max();
    for (const auto& smp : res.samples)
        if (smp.converged && smp.e_n_per_mm < 1e-3 * emax)
            res.mechanisms_deg.push_back(smp.theta_deg);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

} // namespace pdw::sim

// The search space of `pdwcam inverse`: the sites of the searched cell, their allowed states
// and the symmetry group that maps the pattern and the allowed states onto themselves.
#include "core/error.hpp"
#include "design/patterns.hpp"
#include "design/strand_graph.hpp"
#include "inverse/inverse.hpp"
#include "job/job.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace pdw::inverse {

namespace {

constexpr double POS_TOL_MM = 1e-4;

// The linear parts of the square lattice's point group, in the pattern frame (see Symmetry).
struct Linear {
    double a, b, c, d; // [[a, b], [c, d]]
    Vec2 operator*(Vec2 v) const { return {a * v.x + b * v.y, c * v.x + d * v.y}; }
};
Linear point_op(int p) {
    if (p < 4) {
        double t = p * PI / 2;
        double cs = std::round(std::cos(t)), sn = std::round(std::sin(t));
        return {cs, -sn, sn, cs};
    }
    double t = 2 * (p - 4) * PI / 4; // reflection about the axis at (p - 4) * 45 degrees
    double cs = std::round(std::cos(t)), sn = std::round(std::sin(t));
    return {cs, sn, sn, -cs};
}

bool parallel(Vec2 a, Vec2 b) {
    return std::abs(std::abs(dot(normalized(a), normalized(b))) - 1) < 1e-6;
}

} // namespace

Assignment Space::apply(const Symmetry& g, const Assignment& x) const {
    Assignment y(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
        std::uint8_t s = x[k];
        if (s != Fused && g.swap[k])
            s = s == Slide0 ? Slide1 : Slide0;
        y[static_cast<std::size_t>(g.to[k])] = s;
    }
    return y;
}

Assignment Space::canonical(const Assignment& x) const {
    Assignment best = x;
    for (const Symmetry& g : group) {
        Assignment y = apply(g, x);
        if (y < best)
            best = std::move(y);
    }
    return best;
}

bool Space::is_canonical(const Assignment& x) const {
    const std::size_t n = x.size();
    for (const Symmetry& g : group) {
        // Compare the image with x site by site in index order, stopping at the first
        // difference: the image's site m comes from site from[m].
        bool smaller = false;
        for (std::size_t m = 0; m < n; ++m) {
            const auto k = static_cast<std::size_t>(g.from[m]);
            std::uint8_t s = x[k];
            if (s != Fused && g.swap[k])
                s = s == Slide0 ? Slide1 : Slide0;
            if (s != x[m]) {
                smaller = s < x[m];
                break;
            }
        }
        if (smaller)
            return false;
    }
    return true;
}

double Space::assignments() const {
    double n = 1;
    for (const auto& a : allowed)
        n *= static_cast<double>(a.size());
    return n;
}

std::vector<Assignment> Space::classes() const {
    std::vector<Assignment> out;
    const std::size_t n = sites.size();
    std::vector<std::size_t> digit(n, 0);
    Assignment x(n);
    for (std::size_t k = 0; k < n; ++k)
        x[k] = allowed[k][0];
    while (true) {
        if (is_canonical(x))
            out.push_back(x);
        // Next in lexicographic order (the last site varies fastest).
        std::size_t k = n;
        while (k > 0) {
            --k;
            if (++digit[k] < allowed[k].size()) {
                x[k] = allowed[k][digit[k]];
                break;
            }
            digit[k] = 0;
            x[k] = allowed[k][0];
            if (k == 0)
                return out;
        }
        if (n == 0)
            return out;
    }
}

std::size_t Space::class_size(const Assignment& x) const {
    std::set<Assignment> seen;
    for (const Symmetry& g : group)
        seen.insert(apply(g, x));
    return seen.size();
}

double Space::source_theta(int point, double theta_deg) const {
    double t;
    if (point < 4)
        t = theta_deg - 90.0 * point;
    else
        t = 2 * (45.0 * (point - 4) + pattern_rotation_deg) - theta_deg;
    t = std::fmod(t, 180.0);
    return t < 0 ? t + 180 : t;
}

std::vector<std::vector<std::vector<std::string>>> Space::cell_codes(const Assignment& x) const {
    std::vector<std::vector<std::vector<std::string>>> rows_out(
        static_cast<std::size_t>(rows),
        std::vector<std::vector<std::string>>(
            static_cast<std::size_t>(columns),
            std::vector<std::string>(static_cast<std::size_t>(locals), "F")));
    for (std::size_t k = 0; k < sites.size(); ++k) {
        const Site& s = sites[k];
        std::string code = x[k] == Fused ? "F" : s.code[x[k] == Slide0 ? 0 : 1];
        rows_out[static_cast<std::size_t>(rows - 1 - s.j)][static_cast<std::size_t>(s.i)]
                [static_cast<std::size_t>(s.local)] = code;
    }
    return rows_out;
}

std::string Space::text(const Assignment& x) const {
    // Rows top first, as the design's cell is written; lattice units by spaces, rows by "/".
    std::string t;
    for (int j = rows - 1; j >= 0; --j)
        for (int i = 0; i < columns; ++i)
            for (int l = 0; l < locals; ++l) {
                const std::size_t k = static_cast<std::size_t>((j * columns + i) * locals + l);
                if (l == 0 && (i > 0 || j < rows - 1))
                    t += i == 0 ? "/" : " ";
                if (x[k] == Fused)
                    t += "F";
                else {
                    const std::string& c = sites[k].code[x[k] == Slide0 ? 0 : 1];
                    t += c == "S1" ? "1" : c == "S2" ? "2" : c;
                }
            }
    return t;
}

Space build_space(const design::Design& base, int columns, int rows,
                  const std::vector<std::string>& codes, const std::string& file,
                  const std::string& where) {
    if (base.patterns.size() != 1)
        throw InputError(file, where,
                         "the base design has " + std::to_string(base.patterns.size()) +
                             " patterns; inverse design needs one grid, squares or circles "
                             "pattern");
    const design::Pattern& p = base.patterns[0];
    std::string why;
    auto lattice = design::pattern_lattice(p, &why);
    if (!lattice)
        throw InputError(file, where, "the base design's pattern is not periodic: " + why);
    Space sp;
    sp.kind = lattice->kind;
    sp.columns = columns;
    sp.rows = rows;
    sp.pattern_rotation_deg = p.rotation_deg;
    // A patch of 3 x 3 cells; the sites are the middle cell's crossings.
    design::Design patch = base;
    patch.overrides.clear();
    patch.simulation.reset();
    patch.connections = {};
    patch.patterns[0].connections = {};
    design::resize_to_lattice(patch.patterns[0], 3 * columns, 3 * rows);
    const design::StrandGraph g = job::strand_graph(patch);
    const double rot = p.rotation_deg * PI / 180;
    auto local = [&](Vec2 v) { return rotated(v, -rot); };
    std::map<std::tuple<int, int, int>, Site> found;
    for (const design::Crossing& c : g.crossings) {
        const auto& L = c.lattice;
        if (!L.valid || L.i < columns || L.i >= 2 * columns || L.j < rows || L.j >= 2 * rows)
            continue;
        Site s;
        s.i = L.i - columns;
        s.j = L.j - rows;
        s.local = L.local;
        s.pos = local(c.pos - p.offset_mm);
        for (int k = 0; k < 2; ++k)
            s.tangent[k] = local(g.strands[c.strand[k]].tangent_at(c.s[k]));
        found[{s.j, s.i, s.local}] = s;
    }
    int locals = 0;
    for (const auto& [key, s] : found)
        locals = std::max(locals, s.local + 1);
    if (found.empty() || found.size() != static_cast<std::size_t>(columns * rows * locals))
        throw InputError(file, where,
                         "could not find the " + std::to_string(columns) + " x " +
                             std::to_string(rows) + " cell's crossings in the base pattern");
    sp.locals = locals;
    for (auto& [key, s] : found) {
        // H / V where the strands' directions tell them apart clearly (grids, squares),
        // else the first / second strand (circles).
        double h0 = std::abs(s.tangent[0].x) - std::abs(s.tangent[0].y);
        double h1 = std::abs(s.tangent[1].x) - std::abs(s.tangent[1].y);
        if (sp.kind != "circles" && std::abs(h0 - h1) > 0.5) {
            s.code[0] = h0 > h1 ? "H" : "V";
            s.code[1] = h0 > h1 ? "V" : "H";
        } else {
            s.code[0] = "S1";
            s.code[1] = "S2";
        }
        sp.sites.push_back(s);
    }
    const std::size_t n = sp.sites.size();
    // Allowed states per site.
    for (std::size_t k = 0; k < n; ++k) {
        const Site& s = sp.sites[k];
        std::set<std::uint8_t> a;
        for (const std::string& code : codes) {
            if (code == "F")
                a.insert(Fused);
            else if (code == "S") {
                a.insert(Slide0);
                a.insert(Slide1);
            } else if (code == "S1")
                a.insert(Slide0);
            else if (code == "S2")
                a.insert(Slide1);
            else if (code == "H" || code == "V") {
                // As the design's rule: the strand whose direction is nearer x (H) / y (V); a
                // tie (circles at 45 degrees) picks the first strand.
                double h0 = std::abs(s.tangent[0].x) - std::abs(s.tangent[0].y);
                double h1 = std::abs(s.tangent[1].x) - std::abs(s.tangent[1].y);
                bool first = std::abs(h0 - h1) < 1e-9 || (code == "H" ? h0 > h1 : h0 < h1);
                a.insert(first ? Slide0 : Slide1);
            } else
                throw InputError(file, where,
                                 "unknown state \"" + code + "\" (F, S, H, V, S1 or S2)");
        }
        sp.allowed.emplace_back(a.begin(), a.end());
    }
    // The symmetry group: x -> Q x + tau (mod the cell's lattice) for each point operation Q
    // that maps the cell's lattice onto itself, over every tau that maps site 0 onto a site.
    const Vec2 A1{lattice->pitch_x_mm * columns, 0}, A2{0, lattice->pitch_y_mm * rows};
    auto on_lattice = [&](Vec2 v) { // v is a lattice vector of the cell
        const Vec2 c = lattice_coordinates(v, A1, A2);
        return std::abs(c.x - std::round(c.x)) < POS_TOL_MM / norm(A1) &&
               std::abs(c.y - std::round(c.y)) < POS_TOL_MM / norm(A2);
    };
    std::set<std::pair<std::vector<int>, std::vector<std::uint8_t>>> seen;
    for (int point = 0; point < 8; ++point) {
        Linear Q = point_op(point);
        if (!on_lattice(Q * A1) || !on_lattice(Q * A2))
            continue;
        for (std::size_t t = 0; t < n; ++t) {
            Vec2 tau = sp.sites[t].pos - Q * sp.sites[0].pos;
            Symmetry sym;
            sym.point = point;
            sym.to.assign(n, -1);
            sym.swap.assign(n, 0);
            std::vector<bool> hit(n, false);
            bool ok = true;
            for (std::size_t k = 0; k < n && ok; ++k) {
                Vec2 img = Q * sp.sites[k].pos + tau;
                Vec2 t0 = Q * sp.sites[k].tangent[0], t1 = Q * sp.sites[k].tangent[1];
                ok = false;
                for (std::size_t m = 0; m < n && !ok; ++m) {
                    if (hit[m] || !on_lattice(img - sp.sites[m].pos))
                        continue;
                    const Site& s = sp.sites[m];
                    if (parallel(t0, s.tangent[0]) && parallel(t1, s.tangent[1]))
                        sym.swap[k] = 0;
                    else if (parallel(t0, s.tangent[1]) && parallel(t1, s.tangent[0]))
                        sym.swap[k] = 1;
                    else
                        break;
                    sym.to[k] = static_cast<int>(m);
                    hit[m] = true;
                    ok = true;
                }
            }
            if (!ok)
                continue;
            // The allowed states must map onto the allowed states.
            for (std::size_t k = 0; k < n && ok; ++k)
                for (std::uint8_t st : sp.allowed[k]) {
                    std::uint8_t im = st == Fused ? st : (sym.swap[k] ? (st ^ 3) : st);
                    const auto& there = sp.allowed[static_cast<std::size_t>(sym.to[k])];
                    if (!std::binary_search(there.begin(), there.end(), im)) {
                        ok = false;
                        break;
                    }
                }
            if (ok && seen.insert({sym.to, sym.swap}).second) {
                sym.from.assign(n, 0);
                for (std::size_t k = 0; k < n; ++k)
                    sym.from[static_cast<std::size_t>(sym.to[k])] = static_cast<int>(k);
                sp.group.push_back(std::move(sym));
            }
        }
    }
    // The identity first (point 0, tau = 0 is the first element found).
    return sp;
}

design::Design with_assignment(const design::Design& base, const Space& sp, const Assignment& x) {
    design::Design d = base;
    d.overrides.clear();
    d.connections = {};
    design::ConnectionRules rules;
    design::CellAssignment cell;
    cell.columns = sp.columns;
    cell.rows = sp.rows;
    cell.types.assign(
        static_cast<std::size_t>(sp.rows),
        std::vector<std::vector<design::ConnectionSpec>>(
            static_cast<std::size_t>(sp.columns),
            std::vector<design::ConnectionSpec>(static_cast<std::size_t>(sp.locals))));
    for (std::size_t k = 0; k < sp.sites.size(); ++k) {
        const Site& s = sp.sites[k];
        design::ConnectionSpec spec;
        if (x[k] != Fused) {
            spec.type = design::ConnectionType::Sliding;
            spec.slider = design::SliderRule{x[k] == Slide0 ? design::SliderRule::Kind::First
                                                            : design::SliderRule::Kind::Second,
                                             ""};
        }
        cell.types[static_cast<std::size_t>(s.j)][static_cast<std::size_t>(s.i)]
                  [static_cast<std::size_t>(s.local)] = spec;
    }
    cell.json_path = d.patterns[0].json_path + "/connections/cell";
    rules.cell = std::move(cell);
    rules.json_path = d.patterns[0].json_path + "/connections";
    d.patterns[0].connections = std::move(rules);
    return d;
}

} // namespace pdw::inverse

// Connection assignment: which crossings are fused or sliding, and which strand slides.
#include "core/error.hpp"
#include "core/text.hpp"
#include "design/strand_graph.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::design {

namespace {

Vec2 to_local(const Pattern& p, Vec2 q) {
    return rotated(q - p.offset_mm, -p.rotation_deg * PI / 180);
}
Vec2 dir_to_local(const Pattern& p, Vec2 d) {
    return rotated(d, -p.rotation_deg * PI / 180);
}

LatticeIndex lattice_index(const Design& d, const StrandGraph& g, const Crossing& c) {
    LatticeIndex li;
    const Strand& a = g.strands[c.strand[0]];
    const Strand& b = g.strands[c.strand[1]];
    if (a.pattern != b.pattern || a.family < 0 || &a == &b)
        return li;
    const Pattern& p = d.patterns[a.pattern];
    if (std::holds_alternative<GridPattern>(p.shape)) {
        const Strand& row = a.family == 0 ? a : b;
        const Strand& col = a.family == 0 ? b : a;
        if (row.family != 0 || col.family != 1)
            return li;
        return {col.lat_i, row.lat_j, 0, true};
    }
    if (std::holds_alternative<SquaresPattern>(p.shape)) {
        const Strand& P = a.family == 0 ? a : b;
        const Strand& Q = a.family == 0 ? b : a;
        if (P.family != 0 || Q.family != 1)
            return li;
        int corner = (P.lat_i - Q.lat_i) + 2 * (P.lat_j - Q.lat_j);
        if (corner < 0 || corner > 3)
            return li;
        double sq = &Q == &a ? c.s[0] : c.s[1];
        Vec2 t = dir_to_local(p, Q.tangent_at(sq));
        int sub = std::abs(t.x) >= std::abs(t.y) ? 0 : 1;
        return {Q.lat_i, Q.lat_j, 2 * corner + sub, true};
    }
    if (std::holds_alternative<CirclesPattern>(p.shape)) {
        const Strand& lo = (a.lat_j < b.lat_j || (a.lat_j == b.lat_j && a.lat_i < b.lat_i)) ? a : b;
        const Strand& hi = &lo == &a ? b : a;
        const auto& cp = std::get<CirclesPattern>(p.shape);
        double pitch = cp.radius_mm * (2 - cp.overlap);
        double w = (cp.columns - 1) * pitch, h = (cp.rows - 1) * pitch;
        Vec2 centre{-w / 2 + lo.lat_i * pitch, -h / 2 + lo.lat_j * pitch};
        Vec2 q = to_local(p, c.pos) - centre;
        if (hi.lat_j == lo.lat_j && hi.lat_i == lo.lat_i + 1)
            return {lo.lat_i, lo.lat_j, q.y < 0 ? 0 : 1, true};
        if (hi.lat_i == lo.lat_i && hi.lat_j == lo.lat_j + 1)
            return {lo.lat_i, lo.lat_j, q.x < 0 ? 2 : 3, true};
    }
    return li;
}

struct Level {
    const ConnectionRules* rules = nullptr;
    int owner_pattern = -1; ///< pattern whose block this is (-1 = design)
    std::string name;       ///< for the "rule" note
};

int resolve_slider(const Design& d, const StrandGraph& g, const Crossing& c, const SliderRule& r,
                   int owner_pattern, const std::string& where) {
    const Strand& a = g.strands[c.strand[0]];
    const Strand& b = g.strands[c.strand[1]];
    switch (r.kind) {
    case SliderRule::Kind::First:
        return 0;
    case SliderRule::Kind::Second:
        return 1;
    case SliderRule::Kind::Self:
        if (a.pattern == owner_pattern)
            return 0;
        if (b.pattern == owner_pattern)
            return 1;
        return 0;
    case SliderRule::Kind::Named: {
        bool ma = a.id == r.name || d.patterns[a.pattern].id == r.name;
        bool mb = b.id == r.name || d.patterns[b.pattern].id == r.name;
        if (ma != mb)
            return ma ? 0 : 1;
        if (ma && mb)
            return 0; // both strands belong to the named pattern: the first slides
        throw InputError(d.file, where,
                         "slider \"" + r.name + "\" names neither strand of crossing " +
                             std::to_string(c.id) + " at " + format_point(c.pos) + " (" + a.id +
                             ", " + b.id + ")");
    }
    case SliderRule::Kind::Horizontal:
    case SliderRule::Kind::Vertical: {
        // Judge direction in the frame of the shared pattern, else of the design.
        const Pattern* frame = a.pattern == b.pattern ? &d.patterns[a.pattern] : nullptr;
        Vec2 ta = a.tangent_at(c.s[0]), tb = b.tangent_at(c.s[1]);
        if (frame) {
            ta = dir_to_local(*frame, ta);
            tb = dir_to_local(*frame, tb);
        }
        double ha = std::abs(ta.x), hb = std::abs(tb.x);
        if (std::abs(ha - hb) < 1e-9)
            return 0; // equally horizontal (e.g. two circles): the first strand
        bool a_more_horizontal = ha > hb;
        if (r.kind == SliderRule::Kind::Horizontal)
            return a_more_horizontal ? 0 : 1;
        return a_more_horizontal ? 1 : 0;
    }
    }
    return 0;
}

} // namespace

void assign_connections(const Design& d, StrandGraph& g) {
    // Overrides first: which crossing each one targets.
    std::vector<const CrossingOverride*> override_of(g.crossings.size(), nullptr);
    for (const auto& ov : d.overrides) {
        int target = -1;
        if (ov.crossing_id) {
            if (*ov.crossing_id < 1 || *ov.crossing_id > static_cast<int>(g.crossings.size()))
                throw InputError(d.file, ov.json_path + "/crossing",
                                 "crossing " + std::to_string(*ov.crossing_id) +
                                     " does not exist (the design has " +
                                     std::to_string(g.crossings.size()) +
                                     " crossings, numbered from 1; `pdwcam show` draws them)");
            target = *ov.crossing_id - 1;
        } else {
            double best = ov.tolerance_mm;
            for (std::size_t i = 0; i < g.crossings.size(); ++i) {
                double dist = norm(g.crossings[i].pos - *ov.at_mm);
                if (dist <= best) {
                    best = dist;
                    target = static_cast<int>(i);
                }
            }
            if (target < 0)
                throw InputError(d.file, ov.json_path + "/at_mm",
                                 "no crossing within " + format_fixed(ov.tolerance_mm, 3) +
                                     " mm of " + format_point(*ov.at_mm) + " (design coordinates)");
        }
        override_of[target] = &ov;
    }

    // The tip crossing of each curve: the one farthest along the curve.
    std::vector<int> tip_of_strand(g.strands.size(), -1);
    for (std::size_t i = 0; i < g.crossings.size(); ++i)
        for (int side = 0; side < 2; ++side) {
            int s = g.crossings[i].strand[side];
            int& t = tip_of_strand[s];
            const Crossing& c = g.crossings[i];
            if (t < 0 || c.s[side] > g.crossings[t].s[g.crossings[t].strand[0] == s ? 0 : 1])
                t = static_cast<int>(i);
        }

    for (std::size_t ci = 0; ci < g.crossings.size(); ++ci) {
        Crossing& c = g.crossings[ci];
        const Strand& a = g.strands[c.strand[0]];
        const Strand& b = g.strands[c.strand[1]];
        c.pattern = a.pattern == b.pattern ? a.pattern : -1;
        c.lattice = lattice_index(d, g, c);

        // Levels from the most to the least specific.
        std::vector<Level> levels;
        for (int side = 0; side < 2; ++side) {
            const Strand& s = g.strands[c.strand[side]];
            const Pattern& p = d.patterns[s.pattern];
            if (std::holds_alternative<CurvePattern>(p.shape) &&
                (side == 0 || c.strand[1] != c.strand[0]))
                levels.push_back({&p.connections, s.pattern, "curve " + p.id});
        }
        if (c.pattern >= 0 && !std::holds_alternative<CurvePattern>(d.patterns[c.pattern].shape))
            levels.push_back({&d.patterns[c.pattern].connections, c.pattern,
                              "pattern " + d.patterns[c.pattern].id});
        levels.push_back({&d.connections, -1, "design default"});

        std::optional<ConnectionType> type;
        std::optional<SliderRule> slider;
        int slider_owner = -1;
        std::string slider_where;
        std::string rule;
        if (const CrossingOverride* ov = override_of[ci]) {
            type = ov->spec.type;
            slider = ov->spec.slider;
            slider_where = ov->json_path + "/slider";
            rule = "override " + ov->json_path;
        }
        for (const Level& L : levels) {
            const ConnectionRules& R = *L.rules;
            if (!type) {
                bool is_tip = false;
                for (int side = 0; side < 2; ++side)
                    is_tip = is_tip || (g.strands[c.strand[side]].pattern == L.owner_pattern &&
                                        tip_of_strand[c.strand[side]] == static_cast<int>(ci));
                if (R.tip && is_tip) {
                    type = *R.tip;
                    rule = L.name + " tip";
                } else if (R.cell && c.lattice.valid && L.owner_pattern == c.pattern) {
                    const CellAssignment& cell = *R.cell;
                    const auto& entry =
                        cell.types[c.lattice.j % cell.rows][c.lattice.i % cell.columns];
                    if (entry.size() > 1 && c.lattice.local >= static_cast<int>(entry.size()))
                        throw InputError(d.file, cell.json_path,
                                         "a cell entry lists " + std::to_string(entry.size()) +
                                             " crossings, but crossing " + std::to_string(c.id) +
                                             " has local index " + std::to_string(c.lattice.local) +
                                             " (list one code, or one per crossing of the cell)");
                    const ConnectionSpec& spec =
                        entry.size() == 1 ? entry[0] : entry[c.lattice.local];
                    type = spec.type;
                    if (spec.slider && !slider) {
                        slider = spec.slider;
                        slider_owner = L.owner_pattern;
                        slider_where = cell.json_path;
                    }
                    rule = L.name + " cell";
                } else if (R.default_type) {
                    type = *R.default_type;
                    rule = L.name;
                }
            }
            if (type && !slider && R.slider) {
                slider = R.slider;
                slider_owner = L.owner_pattern;
                slider_where = R.json_path + "/slider";
            }
        }
        c.type = type.value_or(ConnectionType::Fused);
        if (rule.empty())
            rule = "built-in default";
        c.rule = rule;
        if (c.type == ConnectionType::Sliding) {
            SliderRule r = slider.value_or(SliderRule{});
            if (!slider) {
                // A curve that slides defaults to sliding itself.
                for (const Level& L : levels)
                    if (L.owner_pattern >= 0 &&
                        std::holds_alternative<CurvePattern>(d.patterns[L.owner_pattern].shape)) {
                        r = SliderRule{SliderRule::Kind::Self, ""};
                        slider_owner = L.owner_pattern;
                        break;
                    }
            }
            c.slider = resolve_slider(d, g, c, r, slider_owner, slider_where);
        } else {
            c.slider = -1;
        }
    }
}

namespace {

// Refuses, before anything is generated, patterns whose features are smaller than the strand
// (neighbouring strands would print on top of each other) or whose size no printer bed holds,
// so an absurd design fails in milliseconds instead of after seconds of generation.
void check_scale(const Design& design, const GraphOptions& options) {
    const double w = options.merge_distance_mm;
    constexpr double MAX_CROSSINGS = 1e6;      // a 1000 x 1000 grid; a 250 mm bed holds ~500 x 500
    constexpr std::size_t MAX_POINTS = 200000; // per curve
    auto fail = [&](const Pattern& p, const std::string& key, const std::string& what) {
        throw InputError(design.file, p.json_path + (key.empty() ? "" : "/" + key), what);
    };
    auto mm = [](double v) { return format_number(v, 3) + " mm"; };
    // rows x columns shapes of `per_shape` crossings each, past what any bed holds.
    auto too_many = [&](const Pattern& p, const char* what, int rows, int columns, int per_shape) {
        if (static_cast<double>(rows) * columns * per_shape > MAX_CROSSINGS)
            fail(p, "",
                 std::string("too many ") + what + " (" + std::to_string(rows) + " x " +
                     std::to_string(columns) + ") for any printer bed");
    };
    // No printer bed is 2 m across: larger patterns are refused before their points exist (a
    // 1e6 mm circle would be billions of points).
    constexpr double MAX_EXTENT_MM = 2000;
    auto extent = [&](const Pattern& p, const std::string& key, double size) {
        if (!(size <= MAX_EXTENT_MM))
            fail(p, key,
                 "the pattern would span " + mm(size) + ", more than any printer bed (" +
                     mm(MAX_EXTENT_MM) + ")");
    };
    for (const Pattern& p : design.patterns) {
        if (!(std::abs(p.offset_mm.x) <= MAX_EXTENT_MM && std::abs(p.offset_mm.y) <= MAX_EXTENT_MM))
            fail(p, "offset_mm",
                 "offset " + format_point(p.offset_mm) +
                     " mm places the pattern beyond any printer bed");
        if (const auto* g = std::get_if<GridPattern>(&p.shape)) {
            extent(p, "pitch_mm",
                   std::max((g->columns - 1) * g->pitch_x_mm, (g->rows - 1) * g->pitch_y_mm));
            extent(p, "overhang_mm", 2 * g->overhang_mm);
        } else if (const auto* q = std::get_if<SquaresPattern>(&p.shape)) {
            extent(p, "side_mm", q->side_mm * (std::max(q->columns, q->rows) + 1));
        } else if (const auto* c = std::get_if<CirclesPattern>(&p.shape)) {
            extent(p, "radius_mm",
                   c->radius_mm * (2 - c->overlap) * std::max(c->columns, c->rows) +
                       2 * c->radius_mm);
        } else if (const auto* v = std::get_if<CurvePattern>(&p.shape)) {
            for (std::size_t k = 0; k < v->points.size(); ++k)
                if (!(std::abs(v->points[k].x) <= MAX_EXTENT_MM &&
                      std::abs(v->points[k].y) <= MAX_EXTENT_MM))
                    fail(p, "points/" + std::to_string(k),
                         "point " + format_point(v->points[k]) + " mm lies beyond any printer bed");
        }
        if (const auto* g = std::get_if<GridPattern>(&p.shape)) {
            for (auto [key, pitch] :
                 {std::pair{"pitch_mm", std::min(g->pitch_x_mm, g->pitch_y_mm)}})
                if (pitch < w)
                    fail(p, key,
                         "pitch " + mm(pitch) + " is less than the strand width " + mm(w) +
                             ": neighbouring strands would print on top of each other");
            if (static_cast<double>(g->rows) * g->columns > MAX_CROSSINGS)
                fail(p, "",
                     std::to_string(g->rows) + " x " + std::to_string(g->columns) +
                         " strands make more than 1000000 crossings; no printer bed holds "
                         "that many at a printable pitch");
        } else if (const auto* q = std::get_if<SquaresPattern>(&p.shape)) {
            if (q->side_mm < 2 * w)
                fail(p, "side_mm",
                     "side " + mm(q->side_mm) + " is less than twice the strand width " + mm(w) +
                         ": a square's sides would print on top of each other");
            too_many(p, "squares", q->rows, q->columns, 8);
        } else if (const auto* c = std::get_if<CirclesPattern>(&p.shape)) {
            if (c->radius_mm < w)
                fail(p, "radius_mm",
                     "radius " + mm(c->radius_mm) + " is less than the strand width " + mm(w) +
                         ": the circle would print as a blob");
            // Sampled at ~0.25 mm (64 points at least) per circle: bound the points generated.
            const double per_circle = std::max(64.0, 2 * PI * c->radius_mm / 0.25);
            if (static_cast<double>(c->rows) * c->columns * per_circle > 1e6)
                fail(p, "",
                     std::to_string(c->rows) + " x " + std::to_string(c->columns) +
                         " circles of radius " + mm(c->radius_mm) +
                         " make more than 1000000 strand points; print fewer or smaller circles");
            too_many(p, "circles", c->rows, c->columns, 4);
        } else if (const auto* v = std::get_if<CurvePattern>(&p.shape)) {
            if (v->points.size() > MAX_POINTS)
                fail(p, "points",
                     std::to_string(v->points.size()) + " points: at most " +
                         std::to_string(MAX_POINTS) +
                         " per curve (thin the polyline; pdwcam's splines need far fewer)");
        }
    }
}

} // namespace

StrandGraph build_strand_graph(const Design& design, const GraphOptions& options) {
    check_scale(design, options);
    StrandGraph g;
    g.strands = generate_strands(design);
    g.crossings = find_crossings(g.strands, design.file, options);
    assign_connections(design, g);
    g.along.assign(g.strands.size(), {});
    for (std::size_t i = 0; i < g.crossings.size(); ++i)
        for (int side = 0; side < 2; ++side)
            g.along[g.crossings[i].strand[side]].push_back({static_cast<int>(i), side});
    for (std::size_t s = 0; s < g.strands.size(); ++s)
        std::sort(g.along[s].begin(), g.along[s].end(), [&](auto x, auto y) {
            return g.crossings[x.first].s[x.second] < g.crossings[y.first].s[y.second];
        });
    return g;
}

} // namespace pdw::design

// Connection assignment: which crossings are fused or sliding, and which strand slides.
#include "core/error.hpp"
#include "core/text.hpp"
#include "design/pattern_types.hpp"
#include "design/strand_graph.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::design {

namespace {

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
        std::vector<std::string> known = {"horizontal", "vertical", "first", "second",
                                          "self",       a.id,       b.id};
        for (const Pattern& p : d.patterns)
            known.push_back(p.id);
        const std::string near = nearest_word(r.name, known);
        throw InputError(d.file, where,
                         "slider \"" + r.name + "\" names neither strand of crossing " +
                             std::to_string(c.id) + " at " + format_point(c.pos) + " (" + a.id +
                             ", " + b.id + ")" +
                             (near.empty() ? "" : "; did you mean \"" + near + "\"?") +
                             " (a slider is \"horizontal\", \"vertical\", \"first\", "
                             "\"second\", \"self\" or a strand or pattern id)");
    }
    case SliderRule::Kind::Horizontal:
    case SliderRule::Kind::Vertical: {
        // Judge direction in the frame of the shared pattern, else of the design.
        const Pattern* frame = a.pattern == b.pattern ? &d.patterns[a.pattern] : nullptr;
        Vec2 ta = a.tangent_at(c.s[0]), tb = b.tangent_at(c.s[1]);
        if (frame) {
            ta = detail::dir_to_local(*frame, ta);
            tb = detail::dir_to_local(*frame, tb);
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
        c.lattice = detail::pattern_lattice_index(d, g, c);

        // Levels from the most to the least specific.
        std::vector<Level> levels;
        for (int side = 0; side < 2; ++side) {
            const Strand& s = g.strands[c.strand[side]];
            const Pattern& p = d.patterns[s.pattern];
            if (is_single_strand(p) && (side == 0 || c.strand[1] != c.strand[0]))
                levels.push_back({&p.connections, s.pattern, "curve " + p.id});
        }
        if (c.pattern >= 0 && !is_single_strand(d.patterns[c.pattern]))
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
                    if (L.owner_pattern >= 0 && is_single_strand(d.patterns[L.owner_pattern])) {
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

StrandGraph build_strand_graph(const Design& design, const GraphOptions& options) {
    // Refused before anything is generated: features smaller than the strand, sizes no bed
    // holds (each pattern type's own limits, src/design/pattern_<type>.cpp).
    detail::check_pattern_scale(design, options.merge_distance_mm);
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

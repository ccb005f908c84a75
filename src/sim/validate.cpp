#include "sim/validate.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "design/patterns.hpp"
#include "sim/homogenize.hpp"
#include "sim/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <variant>

namespace pdw::sim {

namespace {

// Strands not connected (through crossings) to the largest group of strands.
void check_connectivity(const design::StrandGraph& g, std::vector<std::string>& warnings) {
    std::size_t n = g.strands.size();
    std::vector<std::size_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::size_t a) {
        while (parent[a] != a)
            a = parent[a] = parent[parent[a]];
        return a;
    };
    for (const auto& c : g.crossings)
        parent[find(c.strand[0])] = find(c.strand[1]);
    std::vector<std::size_t> size(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        ++size[find(i)];
    std::size_t big = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (size[i] > size[big])
            big = i;
    std::vector<std::string> loose;
    std::vector<std::size_t> pieces; // roots of the other connected pieces
    for (std::size_t i = 0; i < n; ++i)
        if (find(i) != big) {
            loose.push_back(g.strands[i].id);
            if (std::find(pieces.begin(), pieces.end(), find(i)) == pieces.end())
                pieces.push_back(find(i));
        }
    if (loose.empty())
        return;
    std::string list;
    for (std::size_t i = 0; i < loose.size() && i < 5; ++i)
        list += (i ? ", " : "") + loose[i];
    if (loose.size() > 5)
        list += " and " + std::to_string(loose.size() - 5) + " more";
    // A piece may hold together by itself; what it lacks is a crossing with the main weave.
    const std::string what = pieces.size() == 1 && loose.size() == 1
                                 ? "it prints as a separate piece"
                                 : "they print as " + std::to_string(pieces.size()) +
                                       " separate piece" + (pieces.size() > 1 ? "s" : "");
    warnings.push_back(std::to_string(loose.size()) + " strand" + (loose.size() > 1 ? "s" : "") +
                       " not connected to the largest piece of the weave by any crossing (" + what +
                       "): " + list);
}

// Sliding crossings whose channel has no travel: the nearest features fixed on the sliding
// strand (fused crossings, channels it carries, strand ends, sharp corners) on both sides are
// within the limit gap (limit_gap: the printed reach of both, or the uniform sliding gap).
void check_sliding_travel(const design::StrandGraph& g, const ModelOptions& model,
                          double strand_width, std::vector<std::string>& warnings) {
    const std::vector<CrossingReach> reach =
        model.feature_reach ? model.feature_reach(g) : std::vector<CrossingReach>{};
    const std::vector<CrossingReach>* r = reach.empty() ? nullptr : &reach;
    struct Feature {
        double s;
        bool slides;
        LimitFeature kind;
        int crossing, side;
    };
    std::vector<std::string> stuck;
    double smallest = 1e300, largest = 0;
    for (std::size_t si = 0; si < g.strands.size(); ++si) {
        const auto& st = g.strands[si];
        std::vector<Feature> features;
        for (auto [c, side] : g.along[si]) {
            const auto& x = g.crossings[c];
            bool slides = x.type == design::ConnectionType::Sliding && x.slider == side;
            features.push_back({x.s[side], slides, LimitFeature::Crossing, c, side});
        }
        if (!st.closed) {
            features.push_back({0, false, LimitFeature::StrandEnd, -1, 0});
            features.push_back({st.length, false, LimitFeature::StrandEnd, -1, 0});
        }
        for (double corner : st.sharp_corners(SHARP_CORNER_DEG))
            features.push_back({corner, false, LimitFeature::Corner, -1, 0});
        for (auto [ci, side] : g.along[si]) {
            const int c = ci; // a plain variable: clang 14 lambdas cannot capture bindings
            const auto& x = g.crossings[c];
            if (!(x.type == design::ConnectionType::Sliding && x.slider == side))
                continue;
            double s = x.s[side], before = 1e300, after = 1e300;
            for (const Feature& f : features) {
                if (f.slides)
                    continue;
                double d = f.s - s;
                auto room = [&](double dist, bool forward) {
                    double gap = limit_gap(model, r, g, strand_width, c, forward, f.kind,
                                           f.crossing, f.side);
                    smallest = std::min(smallest, gap);
                    largest = std::max(largest, gap);
                    return dist - gap;
                };
                if (st.closed) {
                    d = std::fmod(d, st.length);
                    if (d < 0)
                        d += st.length;
                    after = std::min(after, room(d, true));
                    before = std::min(before, room(st.length - d, false));
                } else if (d > 0)
                    after = std::min(after, room(d, true));
                else if (d < 0)
                    before = std::min(before, room(-d, false));
            }
            if (before < 0.1 && after < 0.1)
                stuck.push_back(std::to_string(x.id));
        }
    }
    if (stuck.empty())
        return;
    std::string list;
    for (std::size_t i = 0; i < stuck.size() && i < 8; ++i)
        list += (i ? ", " : "") + stuck[i];
    if (stuck.size() > 8)
        list += " and " + std::to_string(stuck.size() - 8) + " more";
    const std::string gaps = smallest >= largest - 1e-9
                                 ? format_fixed(smallest, 2) + " mm"
                                 : format_fixed(smallest, 2) + "-" + format_fixed(largest, 2) +
                                       " mm, the printed channel's reach plus the feature's";
    warnings.push_back(std::to_string(stuck.size()) + " sliding crossing" +
                       (stuck.size() > 1 ? "s" : "") +
                       " cannot slide (a fused crossing, channel, corner or strand end within " +
                       gaps + " on both sides): " + list);
}

} // namespace

ValidationReport validate_design(const design::Design& design, const design::StrandGraph& graph,
                                 const Section& section, const ModelOptions& model) {
    auto t0 = std::chrono::steady_clock::now();
    ValidationReport rep;
    check_connectivity(graph, rep.warnings);
    check_sliding_travel(graph, model, section.width_mm, rep.warnings);
    std::string why;
    auto cell = find_unit_cell(design, &why);
    // The check costs no more than a bounded amount over the compile: a periodic cell larger
    // than the pattern itself says nothing about it, and one of more than 16 x 16 lattice units
    // is left to `pdwcam preview`.
    if (cell) {
        const auto lattice = design::pattern_lattice(design.patterns[cell->pattern], nullptr);
        const int pc = lattice ? lattice->columns : 0, pr = lattice ? lattice->rows : 0;
        const std::string size = std::to_string(cell->columns) + " x " + std::to_string(cell->rows);
        if (cell->columns > pc || cell->rows > pr) {
            why = "the connection assignment repeats every " + size +
                  " lattice units, more than the pattern has (" + std::to_string(pc) + " x " +
                  std::to_string(pr) + "): it is not a periodic material";
            cell.reset();
        } else if (cell->columns * cell->rows > 256) {
            why = "the periodic cell (" + size +
                  " lattice units) is too large for the quick check (skipped; `pdwcam preview` "
                  "computes it)";
            cell.reset();
        }
    }
    if (cell) {
        HomogenizationOptions o;
        o.directions = 36;        // every 5 degrees: enough to find mechanisms
        o.max_edge_mm = 0.5;      // with 8 edges per link: ~3 % on bending-dominated moduli at any
        o.min_edges_per_link = 8; // pitch (200 % / n^2); `pdwcam preview` refines
        o.model = model;
        try {
            HomogenizationResult h = homogenize(design, section, o);
            rep.stiffness = "predicted stiffness (small strain, " + h.cell.description() +
                            "): " + homogenization_one_line(h);
            bool all_sliding = !graph.crossings.empty();
            for (const auto& c : graph.crossings)
                all_sliding = all_sliding && c.type == design::ConnectionType::Sliding;
            // Every crossing sliding: the mechanism is the point of the design (paper Fig. 3),
            // so the summary line says so; otherwise it may be unintended and is a warning.
            if (!h.mechanisms_deg.empty() && all_sliding)
                rep.stiffness += " (expected: every crossing slides)";
            else if (!h.mechanisms_deg.empty())
                rep.warnings.push_back(
                    "zero-stiffness mechanism: the sheet gives way without resistance near " +
                    format_fixed(h.mechanisms_deg.front(), 1) + " to " +
                    format_fixed(h.mechanisms_deg.back(), 1) +
                    " deg; fuse crossings to stiffen it if it is not intended (see `pdwcam "
                    "preview`)");
        } catch (const std::exception& e) { // the G-code does not depend on it
            rep.stiffness = std::string("no stiffness prediction: ") + e.what();
        }
    } else {
        rep.stiffness =
            "no stiffness prediction: " + why +
            (why.find("preview") == std::string::npos ? " (use `pdwcam simulate`)" : "");
    }
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
}

} // namespace pdw::sim

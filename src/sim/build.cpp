// Builds rod-network models from a strand graph: a finite patch (every strand one rod).
#include "sim/build.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::sim {

void add_rod_from_anchors(RodNetwork& net, int strand, const std::vector<Anchor>& anchors,
                          bool closed, Vec2 closure_shift, double closure_s) {
    const ModelOptions& o = net.options();
    Rod rod;
    rod.strand = strand;
    rod.closed = closed;
    rod.closure_shift = closure_shift;
    rod.closure_s = closure_s;
    auto push_anchor = [&](const Anchor& a) {
        RodVertex v;
        v.node = a.node;
        v.shift = a.shift;
        v.s = a.s;
        v.slide_a = a.slide;
        rod.v.push_back(v);
        rod.fused_vertex.push_back(a.joint);
    };
    for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
        const Anchor& a = anchors[i];
        const Anchor& b = anchors[i + 1];
        push_anchor(a);
        double len = b.s - a.s;
        int n =
            std::max(o.min_edges_per_link, static_cast<int>(std::ceil(len / o.max_edge_mm - 1e-9)));
        for (int k = 1; k < n; ++k) {
            double lam = static_cast<double>(k) / n;
            Node nd;
            nd.strand = strand;
            nd.s = a.s + lam * len;
            nd.rest = net.rest_point(strand, nd.s);
            RodVertex v;
            v.node = net.add_node(nd);
            v.s = nd.s;
            v.slide_a = a.slide;
            v.slide_b = b.slide;
            v.lambda = lam;
            rod.v.push_back(v);
            rod.fused_vertex.push_back(-1);
        }
    }
    push_anchor(anchors.back());
    net.add_rod(std::move(rod));
}

namespace {

// Arc lengths where strand `strand` crosses the boundary of a held region, each with a second
// point a thousandth of an edge inside the region (see ModelOptions::hold_regions).
std::vector<double> clamp_breaks(const RodNetwork& net, int strand, double length, bool closed) {
    const ModelOptions& o = net.options();
    std::vector<double> out;
    if (o.hold_regions.empty() || !(length > 0))
        return out;
    const double step = std::min(0.05, o.max_edge_mm / 8);
    const int n = std::max(8, static_cast<int>(std::ceil(length / step)));
    const double inset = o.max_edge_mm * 1e-3;
    for (const ModelOptions::HoldRegion& hr : o.hold_regions) {
        if (!hr.strands.empty() &&
            std::find(hr.strands.begin(), hr.strands.end(), strand) == hr.strands.end())
            continue;
        const Box2& b = hr.box;
        auto inside = [&](double s) {
            Vec3 p = net.rest_point(strand, s);
            return b.contains({p.x, p.y}, -1e-9);
        };
        bool prev = inside(0);
        for (int k = 1; k <= n; ++k) {
            double s1 = length * k / n;
            bool now = inside(s1);
            if (now != prev) {
                double lo = length * (k - 1) / n, hi = s1; // inside(lo) == prev
                for (int it = 0; it < 60; ++it) {
                    double mid = (lo + hi) / 2;
                    (inside(mid) == prev ? lo : hi) = mid;
                }
                // The boundary point on the inside, and the inset point further in.
                double sb = prev ? lo : hi;
                double si = prev ? sb - inset : sb + inset;
                out.push_back(sb);
                if (closed || (si > 0 && si < length))
                    out.push_back(closed ? std::fmod(si + length, length) : si);
            }
            prev = now;
        }
    }
    return out;
}

} // namespace

std::unique_ptr<RodNetwork> build_patch_model(const design::StrandGraph& graph,
                                              const Section& section, const ModelOptions& options) {
    auto net = std::make_unique<RodNetwork>(graph, section, options);
    const auto& X = graph.crossings;
    // Refined crossing parameters on the rest curves (exact intersections of the splines).
    std::vector<std::array<double, 2>> cs(X.size());
    std::vector<int> node_of(X.size()), joint_of(X.size(), -1), slide_of(X.size(), -1);
    for (std::size_t c = 0; c < X.size(); ++c) {
        cs[c] = {X[c].s[0], X[c].s[1]};
        net->refine_crossing(X[c].strand[0], X[c].strand[1], cs[c][0], cs[c][1]);
        Node nd;
        nd.crossing = static_cast<int>(c);
        nd.rest = net->rest_point(X[c].strand[0], cs[c][0]);
        node_of[c] = net->add_node(nd);
        if (X[c].type == design::ConnectionType::Fused)
            joint_of[c] = net->add_joint(node_of[c], static_cast<int>(c));
        else {
            Slide sl;
            sl.crossing = static_cast<int>(c);
            sl.node = node_of[c];
            sl.rod = X[c].sliding_strand(); // patch: rod index == strand index
            sl.s = cs[c][X[c].slider];
            slide_of[c] = net->add_slide(sl);
        }
    }
    for (std::size_t si = 0; si < graph.strands.size(); ++si) {
        const auto& st = graph.strands[si];
        int strand = static_cast<int>(si);
        std::vector<Anchor> anchors;
        // A plain node on the strand at arc length s (an end, or a clamp's boundary).
        auto plain_anchor = [&](double s, bool is_end) {
            Node nd;
            nd.strand = strand;
            nd.s = s;
            nd.strand_end = is_end;
            nd.rest = net->rest_point(strand, s);
            Anchor a;
            a.node = net->add_node(nd);
            a.s = s;
            return a;
        };
        auto end_anchor = [&](double s) { return plain_anchor(s, true); };
        if (!st.closed)
            anchors.push_back(end_anchor(0));
        for (auto [c, side] : graph.along[si]) {
            Anchor a;
            a.node = node_of[c];
            a.s = cs[c][side];
            a.joint = joint_of[c];
            a.slide = (X[c].type == design::ConnectionType::Sliding && X[c].slider == side)
                          ? slide_of[c]
                          : -1;
            anchors.push_back(a);
        }
        for (double bs : clamp_breaks(*net, strand, st.length, st.closed)) {
            bool near = !st.closed && (bs < 1e-9 || bs > st.length - 1e-9);
            for (const Anchor& a : anchors)
                near = near || std::abs(a.s - bs) < 1e-6;
            if (!near)
                anchors.push_back(plain_anchor(bs, false));
        }
        std::sort(anchors.begin() + (st.closed ? 0 : 1), anchors.end(),
                  [](const Anchor& a, const Anchor& b) { return a.s < b.s; });
        if (st.closed) {
            if (anchors.empty()) { // a loop that crosses nothing
                Node nd;
                nd.strand = strand;
                nd.rest = net->rest_point(strand, 0);
                Anchor a;
                a.node = net->add_node(nd);
                anchors.push_back(a);
            }
            Anchor closure = anchors.front();
            closure.s += st.length;
            anchors.push_back(closure);
            add_rod_from_anchors(*net, strand, anchors, true, {}, st.length);
        } else {
            anchors.push_back(end_anchor(st.length));
            add_rod_from_anchors(*net, strand, anchors, false, {}, 0);
        }
    }
    net->finalize();
    return net;
}

} // namespace pdw::sim

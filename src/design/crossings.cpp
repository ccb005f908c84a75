// Crossing detection with CGAL's exact predicates. The only translation unit that includes CGAL.
#include "core/error.hpp"
#include "core/text.hpp"
#include "design/strand_graph.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace pdw::design {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
using Segment = K::Segment_2;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 2, std::size_t>;

struct Seg {
    int strand;
    std::size_t k; // segment index on the strand
    Segment seg;
};

struct Hit {
    int a, b;           // strands, a <= b
    std::size_t ka, kb; // segments
    Vec2 pos;
    bool at_vertex;
};

Vec2 to_vec(const Point& p) {
    return {CGAL::to_double(p.x()), CGAL::to_double(p.y())};
}

bool adjacent(const Strand& st, std::size_t k1, std::size_t k2) {
    std::size_t n = st.segment_count();
    if (k1 == k2)
        return true;
    std::size_t d = k1 > k2 ? k1 - k2 : k2 - k1;
    return d == 1 || (st.closed && d == n - 1);
}

// Direction of the strand just before and just after arc position of vertex v.
// Returns false when v is an end of an open strand.
bool vertex_neighbours(const Strand& st, std::size_t v, Vec2& prev, Vec2& next) {
    std::size_t n = st.points.size();
    if (!st.closed && (v == 0 || v == n - 1))
        return false;
    prev = st.points[(v + n - 1) % n];
    next = st.points[(v + 1) % n];
    return true;
}

// Which vertex of segment k of strand st lies exactly on `other` (exact predicate), if any.
int vertex_on(const Strand& st, std::size_t k, const Segment& other) {
    std::size_t n = st.points.size();
    Point p0(st.points[k].x, st.points[k].y);
    Point p1(st.points[(k + 1) % n].x, st.points[(k + 1) % n].y);
    if (other.has_on(p0))
        return static_cast<int>(k);
    if (other.has_on(p1))
        return static_cast<int>((k + 1) % n);
    return -1;
}

// Does strand A pass through vertex point c from one side of B to the other?
// aprev/anext: A's neighbours of the point; bdirs: B's neighbour points around c.
bool separates(Vec2 c, Vec2 aprev, Vec2 anext, Vec2 bprev, Vec2 bnext) {
    auto ang = [&](Vec2 p) { return std::atan2(p.y - c.y, p.x - c.x); };
    double a1 = ang(aprev), a2 = ang(anext), b1 = ang(bprev), b2 = ang(bnext);
    // Normalise angles relative to a1 into [0, 2π).
    auto rel = [&](double x) {
        double r = std::fmod(x - a1, 2 * PI);
        return r < 0 ? r + 2 * PI : r;
    };
    double ra2 = rel(a2), rb1 = rel(b1), rb2 = rel(b2);
    bool b1_in = rb1 > 0 && rb1 < ra2;
    bool b2_in = rb2 > 0 && rb2 < ra2;
    bool degenerate = rb1 == 0 || rb2 == 0 || rb1 == ra2 || rb2 == ra2;
    return !degenerate && b1_in != b2_in;
}

double acute_angle_deg(Vec2 u, Vec2 v) {
    double c = std::abs(dot(normalized(u), normalized(v)));
    return std::acos(std::clamp(c, 0.0, 1.0)) * 180.0 / PI;
}

// Two strands closer than the strand width anywhere but at a crossing would print one bead on
// top of the other (or fuse where the design says nothing): parallel strands, a strand ending
// next to another, a strand passing by a circle, a hairpin or a curve running alongside
// itself. Box intersection on boxes grown by the width finds the candidate segment pairs; a
// pair that crosses, or whose closest points lie in the footprint of a crossing of the same
// two strands, is fine.
void check_clearance(const std::vector<Strand>& strands, const std::vector<Seg>& segs,
                     const std::vector<Crossing>& crossings, const std::string& file,
                     const GraphOptions& options) {
    const double w = options.merge_distance_mm;
    if (!(w > 0))
        return;
    std::vector<Box> boxes;
    boxes.reserve(segs.size());
    for (std::size_t i = 0; i < segs.size(); ++i) {
        const Segment& sg = segs[i].seg;
        double lo[2] = {std::min(sg.source().x(), sg.target().x()) - w / 2,
                        std::min(sg.source().y(), sg.target().y()) - w / 2};
        double hi[2] = {std::max(sg.source().x(), sg.target().x()) + w / 2,
                        std::max(sg.source().y(), sg.target().y()) + w / 2};
        boxes.emplace_back(lo, hi, i);
    }
    std::map<std::pair<int, int>, std::vector<int>> by_pair;
    for (std::size_t i = 0; i < crossings.size(); ++i)
        by_pair[{crossings[i].strand[0], crossings[i].strand[1]}].push_back(static_cast<int>(i));
    auto report = [&](const Box& ba, const Box& bb) {
        const Seg& A0 = segs[ba.info()];
        const Seg& B0 = segs[bb.info()];
        const Seg& A = A0.strand <= B0.strand ? A0 : B0;
        const Seg& B = A0.strand <= B0.strand ? B0 : A0;
        const Strand& sa = strands[A.strand];
        const Strand& sb = strands[B.strand];
        Vec2 a0 = to_vec(A.seg.source()), a1 = to_vec(A.seg.target());
        Vec2 b0 = to_vec(B.seg.source()), b1 = to_vec(B.seg.target());
        if (CGAL::do_intersect(A.seg, B.seg))
            return; // a crossing (or an overlap, refused above)
        // Each endpoint against the other segment: the places where the two may come close.
        auto closest = [](Vec2 p, Vec2 q0, Vec2 q1) {
            Vec2 d = q1 - q0;
            double l2 = dot(d, d);
            double t = l2 > 0 ? std::clamp(dot(p - q0, d) / l2, 0.0, 1.0) : 0.0;
            return q0 + t * d;
        };
        struct Near {
            Vec2 pa, pb;
        };
        const Near cand[4] = {{a0, closest(a0, b0, b1)},
                              {a1, closest(a1, b0, b1)},
                              {closest(b0, a0, a1), b0},
                              {closest(b1, a0, a1), b1}};
        double dist = 1e300;
        Vec2 pa, pb;
        for (const Near& nc : cand) {
            const double d = norm(nc.pa - nc.pb);
            if (d >= w * (1 - 1e-9))
                continue;
            if (A.strand == B.strand) {
                // Points of one strand within two widths of arc length are its own neighbourhood.
                double ta = sa.s[A.k] + norm(nc.pa - a0), tb = sa.s[B.k] + norm(nc.pb - b0);
                double gap = std::abs(ta - tb);
                if (sa.closed)
                    gap = std::min(gap, sa.length - gap);
                if (gap < 2 * w)
                    continue;
            }
            bool at_crossing = false;
            auto it = by_pair.find({A.strand, B.strand});
            if (it != by_pair.end())
                for (int ci : it->second) {
                    const Crossing& c = crossings[ci];
                    double sin_t = std::sin(c.angle_deg * PI / 180.0);
                    double reach = w / std::max(sin_t, 1e-3) + w;
                    at_crossing =
                        at_crossing || (norm(nc.pa - c.pos) < reach && norm(nc.pb - c.pos) < reach);
                }
            if (!at_crossing && d < dist) {
                dist = d;
                pa = nc.pa;
                pb = nc.pb;
            }
        }
        if (dist >= 1e299)
            return;
        throw InputError(
            file, "",
            (A.strand == B.strand ? "strand " + sa.id + " runs alongside itself"
                                  : "strands " + sa.id + " and " + sb.id + " pass") +
                " " + format_fixed(dist, 3) + " mm apart at " + format_point(0.5 * (pa + pb)) +
                " (design coordinates) without crossing there, closer than the strand width " +
                format_fixed(w, 3) +
                " mm: the beads would print on top of each other or fuse where the design says "
                "nothing; move them apart or let them cross");
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), report);
}

} // namespace

std::vector<Crossing> find_crossings(const std::vector<Strand>& strands, const std::string& file,
                                     const GraphOptions& options) {
    std::vector<Seg> segs;
    std::vector<Box> boxes;
    for (std::size_t si = 0; si < strands.size(); ++si) {
        const Strand& st = strands[si];
        std::size_t n = st.points.size();
        for (std::size_t k = 0; k < st.segment_count(); ++k) {
            Vec2 a = st.points[k], b = st.points[(k + 1) % n];
            segs.push_back({static_cast<int>(si), k, Segment(Point(a.x, a.y), Point(b.x, b.y))});
            double lo[2] = {std::min(a.x, b.x), std::min(a.y, b.y)};
            double hi[2] = {std::max(a.x, b.x), std::max(a.y, b.y)};
            boxes.emplace_back(lo, hi, segs.size() - 1);
        }
    }

    std::vector<Hit> hits;
    auto report = [&](const Box& ba, const Box& bb) {
        const Seg& A0 = segs[ba.info()];
        const Seg& B0 = segs[bb.info()];
        const Seg& A = A0.strand <= B0.strand ? A0 : B0;
        const Seg& B = A0.strand <= B0.strand ? B0 : A0;
        if (A.strand == B.strand && adjacent(strands[A.strand], A.k, B.k))
            return;
        if (!CGAL::do_intersect(A.seg, B.seg))
            return;
        auto result = CGAL::intersection(A.seg, B.seg);
        if (!result)
            return;
        if (const Segment* overlap = boost::get<Segment>(&*result)) {
            Vec2 p = to_vec(overlap->source()), q = to_vec(overlap->target());
            throw InputError(file, "",
                             "strands " + strands[A.strand].id + " and " + strands[B.strand].id +
                                 " overlap along " + format_point(p) + " - " + format_point(q) +
                                 " (design coordinates); strands may only cross");
        }
        const Point* p = boost::get<Point>(&*result);
        bool vtx = vertex_on(strands[A.strand], A.k, B.seg) >= 0 ||
                   vertex_on(strands[B.strand], B.k, A.seg) >= 0;
        hits.push_back({A.strand, B.strand, A.k, B.k, to_vec(*p), vtx});
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), report);

    // Hits at polyline vertices are found by several segment pairs: keep one per place, after
    // checking that the strands really cross there (not touch).
    std::sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) {
        return std::tie(x.a, x.b, x.ka, x.kb) < std::tie(y.a, y.b, y.ka, y.kb);
    });
    std::vector<Crossing> out;
    std::vector<Hit> vertex_hits;
    for (const Hit& h : hits) {
        if (!h.at_vertex) {
            Crossing c;
            c.strand[0] = h.a;
            c.strand[1] = h.b;
            const Strand& sa = strands[h.a];
            const Strand& sb = strands[h.b];
            c.s[0] = sa.s[h.ka] + norm(h.pos - sa.points[h.ka]);
            c.s[1] = sb.s[h.kb] + norm(h.pos - sb.points[h.kb]);
            if (h.a == h.b && c.s[0] > c.s[1])
                std::swap(c.s[0], c.s[1]);
            c.pos = h.pos;
            c.angle_deg =
                acute_angle_deg(sa.points[(h.ka + 1) % sa.points.size()] - sa.points[h.ka],
                                sb.points[(h.kb + 1) % sb.points.size()] - sb.points[h.kb]);
            out.push_back(c);
            continue;
        }
        bool dup = false;
        for (const Hit& v : vertex_hits)
            dup = dup || (v.a == h.a && v.b == h.b && norm(v.pos - h.pos) < 1e-7);
        if (dup)
            continue;
        vertex_hits.push_back(h);
        const Strand& sa = strands[h.a];
        const Strand& sb = strands[h.b];
        // Neighbourhoods of the contact point on each strand.
        auto around = [&](const Strand& st, std::size_t k, Vec2 p, Vec2& prev, Vec2& next,
                          bool& is_end) {
            std::size_t n = st.points.size();
            Vec2 a = st.points[k], b = st.points[(k + 1) % n];
            is_end = false;
            if (norm(p - a) < 1e-9) {
                if (!vertex_neighbours(st, k, prev, next))
                    is_end = true;
            } else if (norm(p - b) < 1e-9) {
                if (!vertex_neighbours(st, (k + 1) % n, prev, next))
                    is_end = true;
            } else {
                prev = a;
                next = b;
            }
        };
        Vec2 ap, an, bp, bn;
        bool a_end, b_end;
        around(sa, h.ka, h.pos, ap, an, a_end);
        around(sb, h.kb, h.pos, bp, bn, b_end);
        if (a_end || b_end)
            throw InputError(file, "",
                             "strand " + (a_end ? sa.id : sb.id) + " ends on strand " +
                                 (a_end ? sb.id : sa.id) + " at " + format_point(h.pos) +
                                 " (design coordinates): a touching contact, not a crossing; "
                                 "extend or shorten the strand");
        if (!separates(h.pos, ap, an, bp, bn))
            throw InputError(file, "",
                             "strands " + sa.id + " and " + sb.id + " touch without crossing at " +
                                 format_point(h.pos) +
                                 " (design coordinates): tangential contact is not "
                                 "supported");
        Crossing c;
        c.strand[0] = h.a;
        c.strand[1] = h.b;
        c.pos = h.pos;
        c.s[0] = sa.s[h.ka] + norm(h.pos - sa.points[h.ka]);
        c.s[1] = sb.s[h.kb] + norm(h.pos - sb.points[h.kb]);
        if (h.a == h.b && c.s[0] > c.s[1])
            std::swap(c.s[0], c.s[1]);
        c.angle_deg = acute_angle_deg(an - ap, bn - bp);
        out.push_back(c);
    }

    // Tangential contact of smooth curves shows up as very shallow crossings.
    for (const Crossing& c : out)
        if (c.angle_deg < options.min_angle_deg)
            throw InputError(file, "",
                             "strands " + strands[c.strand[0]].id + " and " +
                                 strands[c.strand[1]].id + " meet at " + format_point(c.pos) +
                                 " (design coordinates) at " + format_fixed(c.angle_deg, 2) +
                                 " degrees, which is tangential contact (minimum crossing "
                                 "angle " +
                                 format_fixed(options.min_angle_deg, 1) + " degrees)");

    // More than two strands in one point, or two crossings of one pair within the merge
    // distance (a near-tangency): spatial hash on the merge distance.
    double cell = std::max(options.merge_distance_mm, 1e-6);
    std::unordered_map<long long, std::vector<int>> bins;
    auto key = [&](long long ix, long long iy) { return ix * 73856093LL ^ iy * 19349663LL; };
    for (std::size_t i = 0; i < out.size(); ++i) {
        long long ix = static_cast<long long>(std::floor(out[i].pos.x / cell));
        long long iy = static_cast<long long>(std::floor(out[i].pos.y / cell));
        bins[key(ix, iy)].push_back(static_cast<int>(i));
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
        const Crossing& c = out[i];
        long long ix = static_cast<long long>(std::floor(c.pos.x / cell));
        long long iy = static_cast<long long>(std::floor(c.pos.y / cell));
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy) {
                auto it = bins.find(key(ix + dx, iy + dy));
                if (it == bins.end())
                    continue;
                for (int j : it->second) {
                    if (j <= static_cast<int>(i))
                        continue;
                    const Crossing& d = out[j];
                    if (norm(c.pos - d.pos) >= options.merge_distance_mm)
                        continue;
                    std::vector<int> ids = {c.strand[0], c.strand[1], d.strand[0], d.strand[1]};
                    std::sort(ids.begin(), ids.end());
                    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
                    if (ids.size() >= 3) {
                        std::string names;
                        for (int s : ids)
                            names += (names.empty() ? "" : ", ") + strands[s].id;
                        throw InputError(
                            file, "",
                            "more than two strands (" + names + ") meet within " +
                                format_fixed(options.merge_distance_mm, 3) + " mm at " +
                                format_point(c.pos) +
                                " (design coordinates); a crossing joins exactly two strands");
                    }
                    throw InputError(file, "",
                                     "strands " + strands[c.strand[0]].id + " and " +
                                         strands[c.strand[1]].id + " cross twice within " +
                                         format_fixed(norm(c.pos - d.pos), 3) + " mm near " +
                                         format_point(c.pos) +
                                         " (design coordinates): nearly tangential contact");
                }
            }
    }

    check_clearance(strands, segs, out, file, options);

    // Stable numbering by position: bottom row first, left to right.
    auto q = [](double v) { return std::llround(v * 1e6); };
    std::sort(out.begin(), out.end(), [&](const Crossing& x, const Crossing& y) {
        return std::make_tuple(q(x.pos.y), q(x.pos.x), x.strand[0], x.strand[1]) <
               std::make_tuple(q(y.pos.y), q(y.pos.x), y.strand[0], y.strand[1]);
    });
    for (std::size_t i = 0; i < out.size(); ++i)
        out[i].id = static_cast<int>(i) + 1;
    return out;
}

} // namespace pdw::design

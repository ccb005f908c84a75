// The squares pattern: a lattice of closed squares, and (interleaved) a second lattice offset by
// half a pitch whose squares cross the first's near their corners.
#include "design/pattern_types.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::design::detail {

namespace {

double pitch_of(const SquaresPattern& q) {
    return 2 * q.side_mm * (1 - q.overlap);
}

std::vector<Vec2> square_loop(Vec2 lo, double side) {
    return {lo, {lo.x + side, lo.y}, {lo.x + side, lo.y + side}, {lo.x, lo.y + side}};
}

} // namespace

bool single_strand(const SquaresPattern&) {
    return false;
}

const char* type_name(std::type_identity<SquaresPattern>) {
    return "squares";
}

SquaresPattern parse_shape(JsonObject& o, std::type_identity<SquaresPattern>) {
    SquaresPattern s;
    s.rows = o.integer("rows", 1, 500);
    s.columns = o.integer("columns", 1, 500);
    s.side_mm = o.positive("side_mm");
    s.overlap = o.in_range("overlap", 0.3, 0.0, 0.49);
    s.interleaved = o.boolean("interleaved", true);
    if (s.interleaved && !(s.overlap > 0))
        o.fail("overlap", "interleaved squares need a positive overlap to cross");
    return s;
}

void check_scale(const Pattern& p, const SquaresPattern& q, const ScaleCheck& check) {
    check.extent(p, "side_mm", q.side_mm * (std::max(q.columns, q.rows) + 1));
    if (q.side_mm < 2 * check.width_mm)
        check.fail(p, "side_mm",
                   "side " + ScaleCheck::mm(q.side_mm) + " is less than twice the strand width " +
                       ScaleCheck::mm(check.width_mm) +
                       ": a square's sides would print on top of each other");
    check.too_many(p, "squares", q.rows, q.columns, 8);
}

void generate(const SquaresPattern& q, int pi, const std::string& pid, const Frame& f,
              std::vector<Strand>& out) {
    const double pitch = pitch_of(q);
    double w = (q.columns - 1) * pitch + q.side_mm, h = (q.rows - 1) * pitch + q.side_mm;
    Vec2 origin{-w / 2, -h / 2};
    auto add = [&](const char* prefix, int family, int i, int j, Vec2 lo) {
        Strand s = make_strand(pid + prefix + std::to_string(i + 1) + "_" + std::to_string(j + 1),
                               pi, square_loop(lo, q.side_mm), true, f);
        s.family = family;
        s.lat_i = i;
        s.lat_j = j;
        out.push_back(std::move(s));
    };
    for (int j = 0; j < q.rows; ++j)
        for (int i = 0; i < q.columns; ++i)
            add(".sq", 0, i, j, origin + Vec2{i * pitch, j * pitch});
    if (!q.interleaved)
        return;
    for (int j = 0; j + 1 < q.rows; ++j)
        for (int i = 0; i + 1 < q.columns; ++i)
            add(".in", 1, i, j, origin + Vec2{i * pitch + pitch / 2, j * pitch + pitch / 2});
}

LatticeIndex lattice_index(const SquaresPattern&, const CrossingOf& x) {
    const Strand& P = x.a.family == 0 ? x.a : x.b; // primary square
    const Strand& Q = x.a.family == 0 ? x.b : x.a; // interleaved square
    if (P.family != 0 || Q.family != 1)
        return {};
    int corner = (P.lat_i - Q.lat_i) + 2 * (P.lat_j - Q.lat_j);
    if (corner < 0 || corner > 3)
        return {};
    Vec2 t = dir_to_local(x.p, Q.tangent_at(x.s_on(Q)));
    int sub = std::abs(t.x) >= std::abs(t.y) ? 0 : 1;
    return {Q.lat_i, Q.lat_j, 2 * corner + sub, true};
}

std::optional<Lattice> lattice(const SquaresPattern& q, std::string* why) {
    if (!q.interleaved) {
        if (why)
            *why = "squares that are not interleaved do not cross";
        return std::nullopt;
    }
    const double pitch = pitch_of(q);
    return Lattice{"squares", pitch, pitch, q.columns, q.rows};
}

void resize(SquaresPattern& q, int columns, int rows) {
    q.columns = columns + 1; // the interleaved squares of n units lie between n + 1 primaries
    q.rows = rows + 1;
}

} // namespace pdw::design::detail

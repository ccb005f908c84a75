// The grid pattern: rows of strands along x, columns along y, crossing at every lattice point.
#include "core/error.hpp"
#include "design/pattern_types.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace pdw::design::detail {

bool single_strand(const GridPattern&) {
    return false;
}

const char* type_name(std::type_identity<GridPattern>) {
    return "grid";
}

GridPattern parse_shape(JsonObject& o, std::type_identity<GridPattern>) {
    GridPattern g;
    g.rows = o.integer("rows", 0, 2000);
    g.columns = o.integer("columns", 0, 2000);
    if (g.rows + g.columns == 0)
        o.fail("rows", "a grid needs at least one strand (rows or columns)");
    if (o.has("pitch_mm") && o.raw("pitch_mm").is_array()) {
        Vec2 pitch = o.vec2("pitch_mm");
        if (!(pitch.x > 0) || !(pitch.y > 0))
            o.fail("pitch_mm", "both pitches must be positive");
        g.pitch_x_mm = pitch.x;
        g.pitch_y_mm = pitch.y;
    } else {
        g.pitch_x_mm = g.pitch_y_mm = o.positive("pitch_mm");
    }
    g.overhang_mm = o.non_negative("overhang_mm", 5.0);
    return g;
}

void check_scale(const Pattern& p, const GridPattern& g, const ScaleCheck& check) {
    check.extent(p, "pitch_mm",
                 std::max((g.columns - 1) * g.pitch_x_mm, (g.rows - 1) * g.pitch_y_mm));
    check.extent(p, "overhang_mm", 2 * g.overhang_mm);
    const double pitch = std::min(g.pitch_x_mm, g.pitch_y_mm);
    if (pitch < check.width_mm)
        check.fail(p, "pitch_mm",
                   "pitch " + ScaleCheck::mm(pitch) + " is less than the strand width " +
                       ScaleCheck::mm(check.width_mm) +
                       ": neighbouring strands would print on top of each other");
    if (static_cast<double>(g.rows) * g.columns > ScaleCheck::MAX_CROSSINGS)
        check.fail(p, "",
                   std::to_string(g.rows) + " x " + std::to_string(g.columns) +
                       " strands make more than 1000000 crossings; no printer bed holds that "
                       "many at a printable pitch");
}

void generate(const GridPattern& g, int pi, const std::string& pid, const Frame& f,
              std::vector<Strand>& out) {
    // With no strands in one direction the others span just twice the overhang.
    double w = std::max(0, g.columns - 1) * g.pitch_x_mm,
           h = std::max(0, g.rows - 1) * g.pitch_y_mm;
    double x0 = -w / 2, y0 = -h / 2;
    for (int j = 0; j < g.rows; ++j) {
        double y = y0 + j * g.pitch_y_mm;
        Strand s = make_strand(pid + ".row" + std::to_string(j + 1), pi,
                               {{x0 - g.overhang_mm, y}, {x0 + w + g.overhang_mm, y}}, false, f);
        s.family = 0;
        s.lat_j = j;
        out.push_back(std::move(s));
    }
    for (int i = 0; i < g.columns; ++i) {
        double x = x0 + i * g.pitch_x_mm;
        Strand s = make_strand(pid + ".col" + std::to_string(i + 1), pi,
                               {{x, y0 - g.overhang_mm}, {x, y0 + h + g.overhang_mm}}, false, f);
        s.family = 1;
        s.lat_i = i;
        out.push_back(std::move(s));
    }
}

LatticeIndex lattice_index(const GridPattern&, const CrossingOf& x) {
    const Strand& row = x.a.family == 0 ? x.a : x.b;
    const Strand& col = x.a.family == 0 ? x.b : x.a;
    if (row.family != 0 || col.family != 1)
        return {};
    return {col.lat_i, row.lat_j, 0, true};
}

std::optional<Lattice> lattice(const GridPattern& g, std::string* why) {
    if (g.rows < 1 || g.columns < 1) {
        if (why)
            *why = "a grid with strands in one direction only has no crossings";
        return std::nullopt;
    }
    return Lattice{"grid", g.pitch_x_mm, g.pitch_y_mm, g.columns, g.rows};
}

void resize(GridPattern& g, int columns, int rows) {
    g.columns = columns;
    g.rows = rows;
    g.overhang_mm = std::max(g.pitch_x_mm, g.pitch_y_mm);
}

} // namespace pdw::design::detail

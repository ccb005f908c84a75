#include "batch/plate.hpp"

#include "gcode/move_emitter.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::batch {

using gcode::Move;
using gcode::Role;
using gcode::Toolpath;

PlateLayout pack_plates(const std::vector<Vec2>& sizes, const presets::Printer& pr,
                        double spacing) {
    PlateLayout out;
    double x0 = pr.bed_x.min + spacing, x1 = pr.bed_x.max - spacing;
    double y0 = pr.bed_y.min + spacing, y1 = pr.bed_y.max - spacing;
    double x = x0, y = y0, shelf = 0;
    out.plates.emplace_back();
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        Vec2 s = sizes[i];
        if (s.x > x1 - x0 || s.y > y1 - y0) {
            out.unplaceable.push_back(i);
            continue;
        }
        if (x + s.x > x1) { // next shelf
            x = x0;
            y += shelf + spacing;
            shelf = 0;
        }
        if (y + s.y > y1) { // next plate
            out.plates.emplace_back();
            x = x0;
            y = y0;
            shelf = 0;
        }
        out.plates.back().push_back({i, {x + s.x / 2, y + s.y / 2}});
        x += s.x + spacing;
        shelf = std::max(shelf, s.y);
    }
    if (out.plates.back().empty())
        out.plates.pop_back();
    return out;
}

namespace {

class Stitcher {
  public:
    explicit Stitcher(const presets::Process& p) : m_p(p) {}
    Toolpath out;

    void begin(Vec3 start) {
        out.start_position = start;
        out.extrusion_bounds = Box2::empty();
        m_em.start_at(start);
    }

    void path(const Toolpath& tp, std::size_t k, int object, const std::string& name) {
        const gcode::PathStart& ps = tp.paths[k];
        if (object != m_object) {
            if (m_object >= 0)
                end_object();
            if (m_named.size() <= static_cast<std::size_t>(object))
                m_named.resize(object + 1, false);
            bool first = !m_named[object];
            m_named[object] = true;
            m_em.command("; printing object " + name + " id:" + std::to_string(object) + " copy 0");
            std::string quoted = name; // M486 A"…": no quote may end the label early
            for (char& c : quoted)
                if (c == '"')
                    c = '\'';
            m_em.command("M486 S" + std::to_string(object) + (first ? " A\"" + quoted + "\"" : ""));
            m_object = object;
            m_object_name = name;
        }
        double fan = ps.role == Role::BottomStrand ? m_p.fan_percent : m_p.bridge_fan_percent;
        if (fan != m_fan) {
            m_em.command(gcode::fan_command(fan));
            m_fan = fan;
        }
        m_em.travel_to(ps.move > 0 ? tp.moves[ps.move - 1].to : tp.start_position);
        out.paths.push_back({out.moves.size(), ps.role, name + ": " + ps.label, 0});
        for (std::size_t i = ps.move; i < ps.end; ++i) {
            const Move& m = tp.moves[i];
            if (m.kind != Move::Kind::Linear)
                continue;
            if (m.to == m_em.pos() && m.e != 0)
                continue; // the part's own retractions: the emitter keeps its own
            if (m.e > 0) {
                m_em.extrude(m.to, m.e, m.feed_mm_per_min, m.role);
                out.filament_mm += m.e;
                out.max_z_mm = std::max(out.max_z_mm, m.to.z);
                out.extrusion_bounds.expand({m.to.x, m.to.y});
            } else {
                m_em.linear(m.to, m.e, m.feed_mm_per_min, m.role);
            }
        }
        out.paths.back().end = out.moves.size();
    }

    void finish(double z_max) {
        if (m_object >= 0)
            end_object();
        m_em.park(z_max);
    }

  private:
    const presets::Process& m_p;
    gcode::MoveEmitter m_em{out, m_p};
    double m_fan = -1;
    int m_object = -1;
    std::string m_object_name;
    std::vector<bool> m_named;

    void end_object() {
        m_em.command("M486 S-1");
        m_em.command("; stop printing object " + m_object_name + " id:" + std::to_string(m_object) +
                     " copy 0");
    }
};

} // namespace

Toolpath stitch_plate(const std::vector<PlatePart>& parts, PlateOrder order,
                      const presets::Process& process) {
    Stitcher st(process);
    if (parts.empty())
        return st.out;
    st.begin(parts[0].toolpath->start_position);
    if (order == PlateOrder::Sequential) {
        for (std::size_t p = 0; p < parts.size(); ++p)
            for (std::size_t k = 0; k < parts[p].toolpath->paths.size(); ++k)
                st.path(*parts[p].toolpath, k, static_cast<int>(p), parts[p].name);
    } else {
        for (Role role : {Role::BottomStrand, Role::TopStrand, Role::Channel})
            for (std::size_t p = 0; p < parts.size(); ++p)
                for (std::size_t k = 0; k < parts[p].toolpath->paths.size(); ++k)
                    if (parts[p].toolpath->paths[k].role == role)
                        st.path(*parts[p].toolpath, k, static_cast<int>(p), parts[p].name);
    }
    st.finish(1e300);
    for (const auto& part : parts) {
        st.out.runs += part.toolpath->runs;
        st.out.channels.insert(st.out.channels.end(), part.toolpath->channels.begin(),
                               part.toolpath->channels.end());
        st.out.lifts.insert(st.out.lifts.end(), part.toolpath->lifts.begin(),
                            part.toolpath->lifts.end());
    }
    return st.out;
}

} // namespace pdw::batch

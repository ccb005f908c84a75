#include "batch/plate.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::batch {

using gcode::Move;
using gcode::Role;
using gcode::Toolpath;

PlateLayout pack_plates(const std::vector<Vec2>& sizes, const gcode::Printer& pr, double spacing) {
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
    explicit Stitcher(const gcode::Process& p) : m_p(p) {}
    Toolpath out;

    void begin(Vec3 start) {
        out.start_position = start;
        out.extrusion_bounds = Box2::empty();
        m_pos = start;
    }

    void path(const Toolpath& tp, std::size_t k, int object, const std::string& name) {
        const gcode::PathStart& ps = tp.paths[k];
        if (object != m_object) {
            if (m_object >= 0)
                end_object();
            bool first = m_named.size() <= static_cast<std::size_t>(object) || !m_named[object];
            if (m_named.size() <= static_cast<std::size_t>(object))
                m_named.resize(object + 1, false);
            m_named[object] = true;
            command("; printing object " + name + " id:" + std::to_string(object) + " copy 0");
            command("M486 S" + std::to_string(object) + (first ? " A\"" + name + "\"" : ""));
            m_object = object;
            m_object_name = name;
        }
        double fan = ps.role == Role::BottomStrand ? m_p.fan_percent : m_p.bridge_fan_percent;
        if (fan != m_fan) {
            int s = static_cast<int>(std::lround(fan / 100.0 * 255.0));
            command(s > 0 ? "M106 S" + std::to_string(s) : "M107");
            m_fan = fan;
        }
        Vec3 start = ps.move > 0 ? tp.moves[ps.move - 1].to : tp.start_position;
        travel_to(start);
        out.paths.push_back({out.moves.size(), ps.role, name + ": " + ps.label, 0});
        for (std::size_t i = ps.move; i < ps.end; ++i) {
            const Move& m = tp.moves[i];
            if (m.kind != Move::Kind::Linear)
                continue;
            bool e_only = m.to == m_pos && m.e != 0;
            if (e_only) {
                if (m.e > 0 && m_retracted)
                    unretract();
                continue; // retractions are the stitcher's own
            }
            if (m.e > 0 && m_retracted)
                unretract();
            add(m);
            if (m.e > 0) {
                out.filament_mm += m.e;
                m_top = std::max(m_top, m.to.z);
                out.max_z_mm = std::max(out.max_z_mm, m.to.z);
                out.extrusion_bounds.expand({m.to.x, m.to.y});
            }
        }
        out.paths.back().end = out.moves.size();
    }

    void finish() {
        if (m_object >= 0)
            end_object();
        retract();
        double clear = m_top + m_p.travel_clearance_mm;
        if (clear > m_pos.z)
            linear({m_pos.x, m_pos.y, clear}, 0, m_p.z_feed_mm_per_min, Role::Travel);
    }

  private:
    const gcode::Process& m_p;
    Vec3 m_pos;
    double m_top = 0, m_fan = -1;
    bool m_retracted = false;
    int m_object = -1;
    std::string m_object_name;
    std::vector<bool> m_named;

    void end_object() {
        command("M486 S-1");
        command("; stop printing object " + m_object_name + " id:" + std::to_string(m_object) +
                " copy 0");
    }
    void command(const std::string& c) {
        Move m;
        m.kind = Move::Kind::Command;
        m.command = static_cast<std::uint32_t>(out.commands.size());
        out.commands.push_back(c);
        out.moves.push_back(m);
    }
    void add(const Move& m) {
        out.moves.push_back(m);
        m_pos = m.to;
    }
    void linear(Vec3 to, double e, double feed, Role role) {
        Move m;
        m.to = to;
        m.e = e;
        m.feed_mm_per_min = feed;
        m.role = role;
        add(m);
    }
    void retract() {
        if (!m_retracted && m_p.retract_length_mm > 0) {
            linear(m_pos, -m_p.retract_length_mm, m_p.retract_feed_mm_per_min, Role::Travel);
            m_retracted = true;
        }
    }
    void unretract() {
        linear(m_pos, m_p.retract_length_mm, m_p.retract_feed_mm_per_min, Role::Travel);
        m_retracted = false;
    }
    void travel_to(Vec3 t) {
        if (std::hypot(std::hypot(t.x - m_pos.x, t.y - m_pos.y), t.z - m_pos.z) < 1e-6)
            return;
        retract();
        double safe = std::max({m_pos.z, m_top + m_p.travel_clearance_mm, t.z});
        if (safe > m_pos.z + 1e-9)
            linear({m_pos.x, m_pos.y, safe}, 0, m_p.z_feed_mm_per_min, Role::Travel);
        linear({t.x, t.y, safe}, 0, m_p.travel_feed_mm_per_min, Role::Travel);
        if (t.z < safe - 1e-9)
            linear(t, 0, m_p.z_feed_mm_per_min, Role::Travel);
    }
};

} // namespace

Toolpath stitch_plate(const std::vector<PlatePart>& parts, PlateOrder order,
                      const gcode::Process& process) {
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
    st.finish();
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

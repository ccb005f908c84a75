#include "gcode/writer.hpp"

#include "core/text.hpp"
#include "gcode/estimate.hpp"
#include "gcode/lint.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pdw::gcode {

namespace {

// Decimals written, in one place: positions to 1 µm (the printers' step is ~5 µm), extrusion to
// 10 nm of filament (sums of 10⁵ moves stay well under a strand's volume error), feeds to
// 0.1 mm/min; temperatures in whole degrees; header figures as the slicer's (time 0.1 s,
// filament 0.01 mm and 1 mm³).
constexpr int E_DECIMALS = 5;
constexpr int FEED_DECIMALS = 1;
constexpr int TEMP_DECIMALS = 0;
constexpr int DIAMETER_DECIMALS = 2;
constexpr int HEIGHT_DECIMALS = 1;
constexpr int TIME_DECIMALS = 1;
constexpr int FILAMENT_MM_DECIMALS = 2;
constexpr int FILAMENT_MASS_DECIMALS = 3;
/// {lift_z_mm}: this far above the print's top, the head's first move of an end G-code (Prusa's
/// profiles lift 1-2 mm before they park).
constexpr double LIFT_BEFORE_PARK_MM = 2.0;
/// Prusa's MK4 / CORE One M555 area: at least this wide, starting this far in front of the print.
constexpr double MBL_MIN_WIDTH_MM = 32.0, MBL_FRONT_MARGIN_MM = 4.0;

// Bytes that must never appear inside a line of G-code.
const std::string CONTROL = [] {
    std::string c;
    for (int i = 0; i < 0x20; ++i)
        c += static_cast<char>(i);
    c += '\x7f';
    return c;
}();

class Emitter {
  public:
    explicit Emitter(Vec3 start)
        : m_x(format_fixed(start.x, XYZ_DECIMALS)), m_y(format_fixed(start.y, XYZ_DECIMALS)),
          m_z(format_fixed(start.z, XYZ_DECIMALS)) {}
    std::string out;

    /// One line of output: whatever text reaches it (design and strand names, preset names and
    /// G-code, labels), it stays one line.
    void line(const std::string& s) {
        if (s.find_first_of(CONTROL) == std::string::npos &&
            s.find("\xE2\x80") == std::string::npos)
            out += s;
        else
            out += single_line(s);
        out += '\n';
    }

    /// Writes "G1" with the words whose printed value changed; nothing if none did.
    void move(const Move& m) {
        std::size_t mark = out.size();
        out += "G1";
        word('X', m.to.x, XYZ_DECIMALS, m_x);
        word('Y', m.to.y, XYZ_DECIMALS, m_y);
        word('Z', m.to.z, XYZ_DECIMALS, m_z);
        if (m.e != 0) {
            out += " E";
            append_fixed(out, m.e, E_DECIMALS);
        }
        word('F', m.feed_mm_per_min, FEED_DECIMALS, m_f);
        if (out.size() == mark + 2)
            out.resize(mark);
        else
            out += '\n';
    }

  private:
    void word(char letter, double v, int decimals, std::string& last) {
        m_tmp.clear();
        append_fixed(m_tmp, v, decimals);
        if (m_tmp == last)
            return;
        out += ' ';
        out += letter;
        out += m_tmp;
        last.swap(m_tmp);
    }
    std::string m_tmp;
    std::string m_x, m_y, m_z, m_f;
};

/// Percent done (100 only at the end) and whole minutes remaining, as M73 reports them.
struct Progress {
    int pct;
    long minutes;
};

Progress progress(double done_s, double total_s) {
    int pct = done_s >= total_s || total_s <= 0
                  ? 100
                  : std::min(99, static_cast<int>(std::floor(100.0 * done_s / total_s)));
    return {pct, std::lround(std::max(0.0, total_s - done_s) / 60.0)};
}

// Progress for both modes (normal P/R, silent Q/S): two lines.
void write_m73(Emitter& g, Progress p) {
    g.line("M73 P" + std::to_string(p.pct) + " R" + std::to_string(p.minutes));
    g.line("M73 Q" + std::to_string(p.pct) + " S" + std::to_string(p.minutes));
}

} // namespace

WriteResult write_gcode(const Toolpath& tp, const presets::PresetSet& ps, const JobInfo& job) {
    const presets::Printer& pr = ps.printer;
    const presets::Process& pc = ps.process;
    double nozzle_c = pc.nozzle_temp_c > 0 ? pc.nozzle_temp_c : ps.material.nozzle_temp_c;
    double bed_c = pc.bed_temp_c >= 0 ? pc.bed_temp_c : ps.material.bed_temp_c;

    MotionEstimate est = estimate_motion(tp.moves, tp.start_position, pr);
    WriteResult res;

    double park_z = std::min(pr.max_height_mm, tp.max_z_mm + pr.park_clearance_mm);
    double lift_z = std::min(pr.max_height_mm, tp.max_z_mm + LIFT_BEFORE_PARK_MM);
    // The print's area for the firmware's mesh bed levelling (M555): the extrusions' extent
    // (bead included) on the bed, and the area Prusa's MK4 / CORE One profiles probe, which
    // reaches 4 mm in front of the print and is at least 32 mm wide (their M555 formula).
    Box2 area = tp.extrusion_bounds;
    if (area.is_empty())
        area = {pr.bed_x.min, pr.bed_y.min, pr.bed_x.min, pr.bed_y.min};
    const double half = pc.strand_width_mm / 2;
    area = {std::max(pr.bed_x.min, area.x_min - half), std::max(pr.bed_y.min, area.y_min - half),
            std::min(pr.bed_x.max, area.x_max + half), std::min(pr.bed_y.max, area.y_max + half)};
    const double mbl_x = std::min(pr.bed_x.max, area.x_min + MBL_MIN_WIDTH_MM) - MBL_MIN_WIDTH_MM;
    const double mbl_y = std::max(pr.bed_y.min, area.y_min) - MBL_FRONT_MARGIN_MM;
    const double mbl_w =
        std::min(pr.bed_x.max, std::max(area.x_min + MBL_MIN_WIDTH_MM, area.x_max)) - mbl_x;
    const double mbl_h = area.y_max - mbl_y;
    auto mm = [](double v) { return format_fixed(v, XYZ_DECIMALS); };
    std::vector<std::pair<std::string, std::string>> vars = {
        {"printer_model", pr.model},
        {"nozzle_diameter_mm", format_fixed(pr.nozzle_diameter_mm, DIAMETER_DECIMALS)},
        {"filament_diameter_mm", format_fixed(pr.filament_diameter_mm, DIAMETER_DECIMALS)},
        {"nozzle_temp_c", format_fixed(nozzle_c, TEMP_DECIMALS)},
        {"bed_temp_c", format_fixed(bed_c, TEMP_DECIMALS)},
        {"park_z_mm", format_fixed(park_z, HEIGHT_DECIMALS)},
        {"max_height_mm", format_fixed(pr.max_height_mm, HEIGHT_DECIMALS)},
        {"lift_z_mm", format_fixed(lift_z, HEIGHT_DECIMALS)},
        {"print_min_x_mm", mm(area.x_min)},
        {"print_min_y_mm", mm(area.y_min)},
        {"print_max_x_mm", mm(area.x_max)},
        {"print_max_y_mm", mm(area.y_max)},
        {"print_size_x_mm", mm(area.x_max - area.x_min)},
        {"print_size_y_mm", mm(area.y_max - area.y_min)},
        {"mbl_x_mm", mm(mbl_x)},
        {"mbl_y_mm", mm(mbl_y)},
        {"mbl_size_x_mm", mm(mbl_w)},
        {"mbl_size_y_mm", mm(mbl_h)},
    };

    // The body first (machine limits, start G-code, toolpath, end G-code), then pdwcam's lint
    // of it: its motion time and filament (the whole file: intro line and parking included)
    // are the figures of the header, so header, manifest and `pdwcam lint` agree.
    Emitter g(tp.start_position);
    g.out.reserve(tp.moves.size() * 40 + 4096); // one allocation: no copying or page faults
    // The machine limits the estimate assumed, as PrusaSlicer writes them: the firmware plans
    // with these whatever its EEPROM holds, so the time in the header is the time it takes.
    // No M203 (feed limits): every feed of the file is within the printer's (checked when the
    // design is read), so it would change nothing on the printer, and PrusaSlicer's viewer,
    // without a slicer config block to tell it the firmware, reads M203 in mm/min and
    // estimated 5 h 14 min for a 17 min print (the 20 x 20 sliding grid).
    auto axes = [](const presets::Axes4& a, int decimals) {
        return "X" + format_fixed(a.x, decimals) + " Y" + format_fixed(a.y, decimals) + " Z" +
               format_fixed(a.z, decimals) + " E" + format_fixed(a.e, decimals);
    };
    g.line("M201 " + axes(pr.max_accel_mm_per_s2, 0) + " ; sets maximum accelerations, mm/sec^2");
    g.line("M204 P" + format_fixed(pr.accel_extruding, 0) + " R" +
           format_fixed(pr.accel_retract, 0) + " T" + format_fixed(pr.accel_travel, 0) +
           " ; sets acceleration (P, T) and retract acceleration (R), mm/sec^2");
    g.line("M205 " + axes(pr.jerk_mm_per_s, 2) + JERK_LINE_COMMENT);
    for (const auto& l : pr.start_gcode)
        g.line(presets::expand_template(l, vars, pr.name + " start_gcode"));
    // The modes the toolpath is written in, whatever the start G-code left (as PrusaSlicer
    // writes them after its start G-code): millimetres, absolute positions, relative E.
    g.line("G21 ; millimetres");
    g.line("G90 ; absolute positions (the toolpath's)");
    g.line("M83 ; relative extrusion (the toolpath's)");
    g.line(TOOLPATH_BEGIN);
    g.line(";LAYER_CHANGE");
    g.line(";Z:" + format_fixed(pc.bed_nozzle_z(), XYZ_DECIMALS));
    g.line(";HEIGHT:" + format_fixed(pc.bed_nozzle_z(), XYZ_DECIMALS));

    std::size_t next_path = 0;
    Role current = Role::Travel;
    bool typed = false;
    double done = 0;
    int last_pct = 0;
    long last_min = std::lround(est.total_s / 60.0);
    for (std::size_t i = 0; i < tp.moves.size(); ++i) {
        while (next_path < tp.paths.size() && tp.paths[next_path].move == i) {
            const PathStart& p = tp.paths[next_path++];
            if (!typed || p.role != current) {
                g.line(std::string(";TYPE:") + role_viewer_name(p.role));
                g.line(std::string(";") + ROLE_COMMENT + role_type_name(p.role));
                // Bead size for viewers (PrusaSlicer draws from these; without them it guesses
                // a layer height from Z steps and draws the channels as blades).
                g.line(";WIDTH:" + format_fixed(pc.strand_width_mm, XYZ_DECIMALS));
                g.line(";HEIGHT:" + format_fixed(pc.bed_nozzle_z(), XYZ_DECIMALS));
                current = p.role;
                typed = true;
            }
            g.line("; " + p.label);
        }
        const Move& m = tp.moves[i];
        if (m.kind == Move::Kind::Command)
            g.line(tp.commands[m.command]);
        else
            g.move(m);
        done += est.move_s[i];
        Progress now = progress(done, est.total_s);
        if ((now.pct > last_pct || now.minutes < last_min) && now.pct < 100) {
            write_m73(g, now);
            last_pct = now.pct;
            last_min = now.minutes;
        }
    }
    g.line(TOOLPATH_END);
    write_m73(g, progress(est.total_s, est.total_s));
    for (const auto& l : pr.end_gcode)
        g.line(presets::expand_template(l, vars, pr.name + " end_gcode"));

    LintOptions lo;
    lo.printer = pr;
    lo.material = ps.material;
    if (ps.material.nozzle_temp_deliberate)
        lo.deliberate_nozzle_temp_c = ps.material.nozzle_temp_c;
    {
        std::istringstream in(g.out);
        res.lint = lint_stream(in, lo);
    }
    const LintStats& st = res.lint.stats;
    res.motion_time_s = st.motion_time_s;
    res.filament_mm = st.filament_mm;
    res.filament_cm3 = st.filament_cm3;
    res.filament_g = st.filament_g;

    Emitter h(tp.start_position);
    h.line("; generated by pdwcam " PDWCAM_VERSION " (Programmable Digital Weaves)");
    h.line("; design: " + job.design_name + " (" + job.design_file + ")");
    h.line("; printer: " + pr.name + "; material: " + ps.material.name + "; process: " + pc.name);
    h.line("; strand width " + format_fixed(pc.strand_width_mm, XYZ_DECIMALS) + " mm, height " +
           format_fixed(pc.strand_height_mm, XYZ_DECIMALS) + " mm; feeds: strands " +
           format_fixed(pc.strand_feed_mm_per_min, FEED_DECIMALS) + ", channels " +
           format_fixed(pc.channel_feed_mm_per_min, FEED_DECIMALS) + ", travel " +
           format_fixed(pc.travel_feed_mm_per_min, FEED_DECIMALS) + " mm/min");
    h.line("; " + std::to_string(job.strands) + " strands printed in " + std::to_string(tp.runs) +
           " runs; " + std::to_string(job.crossings) + " crossings: " + std::to_string(job.fused) +
           " fused, " + std::to_string(job.sliding) + " sliding (" +
           std::to_string(tp.channels.size()) + " channels)");
    if (const std::string ch = channel_summary(tp, pc); !ch.empty())
        h.line("; " + ch);
    h.line("; nozzle " + format_fixed(nozzle_c, TEMP_DECIMALS) + " C, bed " +
           format_fixed(bed_c, TEMP_DECIMALS) + " C");
    h.line("; estimated printing time (normal mode) = " + format_duration(res.motion_time_s));
    h.line("; estimated motion time = " + format_fixed(res.motion_time_s, TIME_DECIMALS) +
           " s (every move of this file, intro line and parking included, as `pdwcam lint` "
           "counts it; heating, homing and mesh levelling not included)");
    h.line("; of which the weave = " + format_fixed(est.total_s, TIME_DECIMALS) + " s, " +
           format_fixed(tp.filament_mm, FILAMENT_MM_DECIMALS) + " mm of filament");
    h.line("; filament used [mm] = " + format_fixed(res.filament_mm, FILAMENT_MM_DECIMALS));
    h.line("; filament used [cm3] = " + format_fixed(res.filament_cm3, FILAMENT_MASS_DECIMALS));
    h.line("; filament used [g] = " + format_fixed(res.filament_g, FILAMENT_MASS_DECIMALS));
    write_m73(h, progress(0, res.motion_time_s));
    // Diagnostics point at lines of the whole file.
    const auto header_lines =
        static_cast<std::uint64_t>(std::count(h.out.begin(), h.out.end(), '\n'));
    for (auto& d : res.lint.diagnostics)
        d.line += header_lines;
    res.text = std::move(h.out);
    res.text += g.out;
    return res;
}

} // namespace pdw::gcode

// The linter: machine state, rules, deposit model and statistics over a streaming reader.
#include "gcode/lint.hpp"

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "gcode/deposit_model.hpp"
#include "gcode/estimate.hpp"
#include "gcode/nozzle_body.hpp"
#include "gcode/reader.hpp"
#include "gcode/toolpath.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <unordered_map>

namespace pdw::gcode {

namespace {

using namespace lint_detail;

std::string mm(double v) {
    return format_fixed(v, 3);
}

/// M302 S below this switches cold-extrusion protection off in effect (E010).
constexpr double MIN_SAFE_COLD_LIMIT_C = 150;
/// W001: printing this close above the cold-extrusion limit.
constexpr double NEAR_COLD_BAND_C = 10;

bool known_command(char letter, int code) {
    if (letter == 'T')
        return code >= 0 && code <= 9;
    if (letter == 'G') {
        static const int g[] = {0, 1, 2, 3, 4, 20, 21, 28, 29, 80, 90, 91, 92};
        return std::find(std::begin(g), std::end(g), code) != std::end(g);
    }
    // Prusa's MK3 firmware and Buddy (MK4, CORE One, XL, MINI): what their profiles write.
    static const int m[] = {17,  18,  73,  74,  75,  76,  77,  78,  82,  83,  84,  104, 105,
                            106, 107, 109, 110, 114, 115, 117, 118, 140, 141, 142, 155, 190,
                            191, 201, 203, 204, 205, 220, 221, 300, 302, 400, 486, 500, 502,
                            555, 569, 572, 591, 593, 600, 601, 602, 702, 862, 900, 907};
    return std::find(std::begin(m), std::end(m), code) != std::end(m);
}

class Linter {
  public:
    explicit Linter(const LintOptions& o)
        : m_opt(o), m_pr(o.printer), m_body(NozzleBody::of(o.printer)),
          m_limits(MotionLimits::from(o.printer)),
          m_planner(m_limits, {0, 0, 0}, [this](std::size_t tag, double s) { on_time(tag, s); }),
          m_af(PI * o.printer.filament_diameter_mm * o.printer.filament_diameter_mm / 4) {
        m_roles.push_back("");
    }

    void line(const GcodeLine& g) {
        m_line = g.number;
        // Roles: a slicer's ";TYPE:", refined by pdwcam's own name of the role where a
        // "; pdwcam role: NAME" line follows it (pdwcam writes PrusaSlicer's names as TYPE).
        const bool type = g.comment.rfind("TYPE:", 0) == 0;
        const bool ours = g.comment.rfind(ROLE_COMMENT, 0) == 0;
        if (type || ours) {
            std::string role(g.comment.substr(type ? 5 : std::string_view(ROLE_COMMENT).size()));
            while (!role.empty() && (role.back() == '\r' || role.back() == ' '))
                role.pop_back();
            m_role = role_index(role);
        }
        if (g.letter == 0) {
            if (g.present)
                report(Rule::Malformed, "parameters without a command");
            return;
        }
        if (!known_command(g.letter, g.code)) {
            report(Rule::UnknownCommand,
                   std::string("unknown command ") + g.letter + std::to_string(g.code) +
                       (g.subcode >= 0 ? "." + std::to_string(g.subcode) : ""));
            return;
        }
        if (g.letter == 'G')
            gcmd(g);
        else if (g.letter == 'M')
            mcmd(g);
    }

    void issue(const ReadIssue& i) {
        m_line = i.line;
        report(i.rule, i.message);
    }

    LintReport finish(std::uint64_t lines, std::uint64_t bytes) {
        m_planner.finish();
        std::vector<std::string> on;
        if (m_nozzle_target > 0)
            on.push_back("the nozzle heater (" + format_fixed(m_nozzle_target, 0) + " C; M104 S0)");
        if (m_bed_target > 0)
            on.push_back("the bed heater (" + format_fixed(m_bed_target, 0) + " C; M140 S0)");
        if (m_fan > 0)
            on.push_back("the part fan (M107)");
        if (m_motors_on)
            on.push_back("the motors (M84)");
        if (!on.empty()) {
            std::string list;
            for (std::size_t i = 0; i < on.size(); ++i)
                list += (i == 0 ? "" : i + 1 == on.size() ? " and " : ", ") + on[i];
            report_at(lines, Rule::LeftOnAtEnd, "left on at the end: " + list);
        }
        LintStats& s = m_rep.stats;
        s.motion_time_s = m_time_offset + m_planner.total_s();
        s.lines = lines;
        s.bytes = bytes;
        s.filament_cm3 = s.filament_mm * m_af / 1000.0;
        s.filament_g = s.filament_cm3 * m_opt.material.density_g_per_cm3;
        for (std::size_t i = 0; i < m_roles.size(); ++i)
            if (m_role_stats[i].moves > 0 || m_role_stats[i].time_s > 0)
                s.by_role[m_roles[i]] = m_role_stats[i];
        return std::move(m_rep);
    }

  private:
    const LintOptions& m_opt;
    const presets::Printer& m_pr;
    NozzleBody m_body;
    MotionLimits m_limits;
    MotionPlanner m_planner;
    double m_af;
    LintReport m_rep;
    std::uint64_t m_line = 0;
    std::map<std::string, std::uint64_t> m_last_line;

    // Machine state.
    bool m_homed = false, m_e_declared = false, m_rel_e = false, m_rel_xyz = false;
    double m_x = 0, m_y = 0, m_z = 0, m_e = 0; // logical
    double m_ox = 0, m_oy = 0, m_oz = 0;       // G92 offsets: machine = logical + offset
    double m_feed = 0, m_feed_mult = 1, m_flow_mult = 1;
    double m_nozzle_target = 0, m_bed_target = 0, m_nozzle_temp = 25, m_bed_temp = 25;
    bool m_nozzle_waited = false;
    double m_fan = 0;
    bool m_motors_on = false;
    /// The firmware's cold-extrusion limit: the printer's, until M302 S moves it.
    double m_cold_limit = m_pr.min_extrusion_temp_c;
    double m_retracted = 0; // filament pulled back (positive)
    std::set<long> m_warned_temps;
    bool m_reported_homing = false, m_reported_emode = false, m_reported_cold = false;
    DepositModel m_deposits;
    double m_last_prune_z = 0;
    double m_max_top = -1e300; // highest deposit top so far
    std::uint32_t m_path = 0;
    double m_path_s = 0;
    /// The path just extruded while the nozzle has not left it sideways: lifting off a strand's
    /// end is not a contact with the strand it has just drawn.
    static constexpr std::uint32_t NO_PATH = 0xffffffffu;
    std::uint32_t m_body_self_path = NO_PATH;

    std::vector<std::string> m_roles;
    std::vector<RoleStats> m_role_stats = std::vector<RoleStats>(1);
    std::size_t m_role = 0;

    std::size_t role_index(const std::string& r) {
        for (std::size_t i = 0; i < m_roles.size(); ++i)
            if (m_roles[i] == r)
                return i;
        if (m_roles.size() >= 256)
            return 0;
        m_roles.push_back(r);
        m_role_stats.emplace_back();
        return m_roles.size() - 1;
    }

    void on_time(std::size_t tag, double s) {
        if (tag < m_role_stats.size())
            m_role_stats[tag].time_s += s;
    }

    void report_at(std::uint64_t line, Rule r, const std::string& msg) {
        const RuleInfo& info = rule_info(r);
        const std::string rule = info.id;
        if (m_opt.ignore.count(rule))
            return;
        auto [it, fresh] = m_last_line.try_emplace(rule, line);
        if (!fresh && it->second == line)
            return; // one finding per rule and line (an arc's chords, a move's deposits)
        it->second = line;
        bool warn = info.severity == Severity::Warning;
        (warn ? m_rep.warnings : m_rep.errors)++;
        if (m_rep.count_by_rule[rule]++ < m_opt.keep_per_rule)
            m_rep.diagnostics.push_back(
                {line, rule, warn ? Severity::Warning : Severity::Error, msg});
    }
    void report(Rule rule, const std::string& msg) { report_at(m_line, rule, msg); }

    // ---- G commands ----
    void gcmd(const GcodeLine& g) {
        switch (g.code) {
        case 0:
        case 1:
            move(g, g.get('X', m_rel_xyz ? 0 : m_x), g.get('Y', m_rel_xyz ? 0 : m_y),
                 g.get('Z', m_rel_xyz ? 0 : m_z));
            break;
        case 2:
        case 3:
            arc(g);
            break;
        case 4: {
            double s = g.has('S') ? g.get('S') : g.get('P') / 1000.0;
            m_planner.stop();
            m_rep.stats.dwell_s += std::max(0.0, s);
            break;
        }
        case 20:
            report(Rule::UnknownCommand,
                   "G20 (inches) is not supported: pdwcam checks millimetre files");
            break;
        case 28:
            m_planner.stop();
            m_homed = true;
            m_motors_on = true;
            // After homing the nozzle is at the axis minima (MK3S: X0 Y-4, Z at the probe).
            m_x = m_pr.limit_x.min - m_ox;
            m_y = m_pr.limit_y.min - m_oy;
            m_z = m_pr.limit_z.min - m_oz;
            m_rep.stats.homing_s += m_pr.homing_s;
            break;
        case 29:
        case 80:
            m_planner.stop();
            // Probing the print area takes the time: G80, a bare G29 (MK3, MINI) or Buddy's
            // G29 P1 over the print area. Buddy's other G29 steps (probing near the purge line
            // with C, interpolating P3.x, activating A, nozzle cleanup P9, absorbing heat G)
            // are short.
            if (g.code == 80 || (!g.has('P') && !g.has('A') && !g.has('G')) ||
                (g.has('P') && g.get('P') == 1 && !g.has('C')))
                m_rep.stats.leveling_s += m_pr.mesh_leveling_s;
            break;
        case 90:
            m_rel_xyz = false;
            break;
        case 91:
            m_rel_xyz = true;
            break;
        case 92:
            if (g.has('X')) {
                m_ox += m_x - g.get('X');
                m_x = g.get('X');
            }
            if (g.has('Y')) {
                m_oy += m_y - g.get('Y');
                m_y = g.get('Y');
            }
            if (g.has('Z')) {
                m_oz += m_z - g.get('Z');
                m_z = g.get('Z');
            }
            if (g.has('E'))
                m_e = g.get('E');
            if (!g.has('X') && !g.has('Y') && !g.has('Z') && !g.has('E'))
                m_e = 0;
            break;
        default:
            break;
        }
    }

    void arc(const GcodeLine& g) {
        double x0 = m_x, y0 = m_y;
        double x1 = g.has('X') ? (m_rel_xyz ? m_x + g.get('X') : g.get('X')) : m_x;
        double y1 = g.has('Y') ? (m_rel_xyz ? m_y + g.get('Y') : g.get('Y')) : m_y;
        double z1 = g.has('Z') ? (m_rel_xyz ? m_z + g.get('Z') : g.get('Z')) : m_z;
        double cx, cy;
        if (g.has('R')) {
            double r = g.get('R'), dx = x1 - x0, dy = y1 - y0, d = std::hypot(dx, dy);
            if (d < 1e-9 || std::abs(r) < d / 2 - 1e-9) {
                report(Rule::Malformed, "arc radius R" + mm(r) + " cannot reach the end point");
                return;
            }
            double h =
                std::sqrt(std::max(0.0, r * r - d * d / 4)) * ((g.code == 2) == (r > 0) ? -1 : 1);
            cx = (x0 + x1) / 2 - h * dy / d;
            cy = (y0 + y1) / 2 + h * dx / d;
        } else {
            cx = x0 + g.get('I');
            cy = y0 + g.get('J');
        }
        double r = std::hypot(x0 - cx, y0 - cy);
        double a0 = std::atan2(y0 - cy, x0 - cx), a1 = std::atan2(y1 - cy, x1 - cx);
        double sweep = a1 - a0;
        if (g.code == 2) { // clockwise
            while (sweep >= 0)
                sweep -= 2 * PI;
        } else {
            while (sweep <= 0)
                sweep += 2 * PI;
        }
        if (std::abs(x1 - x0) < 1e-9 && std::abs(y1 - y0) < 1e-9 && !(g.has('I') || g.has('J')))
            sweep = 0;
        // 1 mm chords, at most 720: clamp before converting (a huge radius overflows an int).
        double chords = std::ceil(std::abs(sweep) * r / 1.0);
        int n = std::isfinite(chords) ? static_cast<int>(std::clamp(chords, 1.0, 720.0)) : 720;
        double e_total = g.has('E') ? (m_rel_e ? g.get('E') : g.get('E') - m_e) : 0.0;
        double zs = m_z;
        for (int k = 1; k <= n; ++k) {
            double t = static_cast<double>(k) / n;
            double a = a0 + sweep * t;
            double px = k == n ? x1 : cx + r * std::cos(a), py = k == n ? y1 : cy + r * std::sin(a);
            segment(px, py, zs + (z1 - zs) * t, e_total / n, g.has('F') ? g.get('F') : m_feed);
        }
        if (g.has('F'))
            m_feed = g.get('F');
        if (g.has('E') && !m_rel_e)
            m_e = g.get('E');
    }

    void move(const GcodeLine& g, double x, double y, double z) {
        double tx = m_rel_xyz ? m_x + x : x, ty = m_rel_xyz ? m_y + y : y,
               tz = m_rel_xyz ? m_z + z : z;
        if (!g.has('X'))
            tx = m_x;
        if (!g.has('Y'))
            ty = m_y;
        if (!g.has('Z'))
            tz = m_z;
        double de = 0;
        if (g.has('E')) {
            de = m_rel_e ? g.get('E') : g.get('E') - m_e;
            if (!m_rel_e)
                m_e = g.get('E');
        }
        if (g.has('F')) {
            if (!(g.get('F') > 0))
                report(Rule::Malformed, "feed F" + mm(g.get('F')) + " is not positive");
            else
                m_feed = g.get('F');
        }
        bool moves_axes = g.has('X') || g.has('Y') || g.has('Z');
        if (moves_axes && !m_homed && !m_reported_homing) {
            report(Rule::MotionBeforeHoming,
                   "motion before homing (G28): the printer does not know where it is");
            m_reported_homing = true;
        }
        segment(tx, ty, tz, de, m_feed);
    }

    /// One straight piece of motion (G0/G1, or a chord of an arc).
    void segment(double tx, double ty, double tz, double de, double feed) {
        double mx0 = m_x + m_ox, my0 = m_y + m_oy, mz0 = m_z + m_oz;
        double mx = tx + m_ox, my = ty + m_oy, mz = tz + m_oz; // machine coordinates
        double dx = mx - mx0, dy = my - my0, dz = mz - mz0;
        double L = std::sqrt(dx * dx + dy * dy + dz * dz);
        bool xy = std::abs(dx) + std::abs(dy) > 1e-9;
        if (m_opt.on_segment && (L > 1e-9 || de != 0))
            m_opt.on_segment({{mx0, my0, mz0}, {mx, my, mz}, de, m_roles[m_role]});
        LintStats& st = m_rep.stats;
        if (L > 1e-9 || de != 0) {
            ++st.moves;
            m_motors_on = true;
        }
        if (de != 0 && !m_e_declared && !m_reported_emode) {
            report(Rule::ExtrusionModeUndeclared,
                   "extrusion before M82 or M83 declared the extrusion mode");
            m_reported_emode = true;
        }
        if (std::abs(de) > m_pr.max_extrusion_length_mm)
            report(Rule::ExtrusionTooLong,
                   "a single extrusion of " + mm(std::abs(de)) + " mm exceeds the firmware's " +
                       mm(m_pr.max_extrusion_length_mm) + " mm (it is refused)");
        if (L > 1e-9) {
            if (!m_pr.limit_x.contains(mx) || !m_pr.limit_y.contains(my) ||
                !m_pr.limit_z.contains(mz))
                report(Rule::OutsideTravelLimits,
                       "move to X" + mm(mx) + " Y" + mm(my) + " Z" + mm(mz) +
                           " is outside the travel limits (X " + mm(m_pr.limit_x.min) + ".." +
                           mm(m_pr.limit_x.max) + ", Y " + mm(m_pr.limit_y.min) + ".." +
                           mm(m_pr.limit_y.max) + ", Z " + mm(m_pr.limit_z.min) + ".." +
                           mm(m_pr.limit_z.max) + "): the firmware clamps it silently");
            if (mz > m_pr.max_height_mm + 1e-9)
                report(Rule::AboveMaxHeight,
                       "Z" + mm(mz) + " is above the maximum height " + mm(m_pr.max_height_mm));
        }
        double fe = feed * m_feed_mult;
        double v = fe / 60.0;
        if (L > 1e-9 && v > 0) {
            double axes[3] = {std::abs(dx), std::abs(dy), std::abs(dz)};
            double maxf[3] = {m_limits.max_feed[0], m_limits.max_feed[1], m_limits.max_feed[2]};
            double clamp = v;
            for (int a = 0; a < 3; ++a)
                if (axes[a] > 1e-12)
                    clamp = std::min(clamp, maxf[a] * L / axes[a]);
            if (clamp < v - 1e-6)
                report(Rule::FeedAboveMaximum,
                       "feed F" + format_fixed(fe, 0) + " exceeds the machine maximum (" +
                           format_fixed(clamp * 60, 0) +
                           " mm/min for this move): the firmware clamps it");
            st.naive_time_s += L / clamp;
        } else if (std::abs(de) > 1e-12 && v > 0) {
            st.naive_time_s += std::abs(de) / std::min(v, m_limits.max_feed[3]);
        }
        bool extruding = de > 0 && xy;
        if (extruding)
            check_near_cold();
        if (de > 0) {
            if (!m_nozzle_waited || m_nozzle_target < m_cold_limit) {
                if (!m_reported_cold) {
                    report(Rule::ColdExtrusion,
                           m_nozzle_target < m_cold_limit
                               ? "extrusion with the nozzle target at " +
                                     format_fixed(m_nozzle_target, 0) +
                                     " C, below the cold-extrusion limit " +
                                     format_fixed(m_cold_limit, 0) + " C (the firmware refuses it)"
                               : "extrusion before the nozzle was waited for (M109)");
                    m_reported_cold = true;
                }
            }
        }
        // Filament: extrusion counts once retractions are made good.
        if (de < 0) {
            m_retracted += -de;
        } else if (de > 0) {
            double refill = std::min(m_retracted, de);
            m_retracted -= refill;
            double net = de - refill;
            st.filament_mm += net;
            m_role_stats[m_role].filament_mm += net;
        }
        if (extruding) {
            double area = de * m_flow_mult * m_af / L;
            double width = std::sqrt(4 * area / PI); // a round strand of the same cross-section
            double hw = width / 2;
            bool in_bed = mx0 - hw >= m_pr.bed_x.min - 1e-6 && mx0 + hw <= m_pr.bed_x.max + 1e-6 &&
                          my0 - hw >= m_pr.bed_y.min - 1e-6 && my0 + hw <= m_pr.bed_y.max + 1e-6 &&
                          mx - hw >= m_pr.bed_x.min - 1e-6 && mx + hw <= m_pr.bed_x.max + 1e-6 &&
                          my - hw >= m_pr.bed_y.min - 1e-6 && my + hw <= m_pr.bed_y.max + 1e-6;
            bool in_purge = m_pr.purge_x.contains(mx0) && m_pr.purge_x.contains(mx) &&
                            m_pr.purge_y.contains(my0) && m_pr.purge_y.contains(my);
            if (!in_bed && !in_purge)
                report(Rule::ExtrusionOutsideBed,
                       "extrusion at X" + mm(mx) + " Y" + mm(my) + " (line width " + mm(width) +
                           ") is outside the bed (X " + mm(m_pr.bed_x.min) + ".." +
                           mm(m_pr.bed_x.max) + ", Y " + mm(m_pr.bed_y.min) + ".." +
                           mm(m_pr.bed_y.max) + ")");
            double max_area = 3 * m_pr.nozzle_diameter_mm * m_pr.nozzle_diameter_mm;
            double flow = area * v;           // mm³/s at the commanded feed
            if (area > max_area && !in_purge) // the intro line is a deliberate thick purge
                report(Rule::FlowTooHigh, "extrusion cross-section " + mm(area) +
                                              " mm^2 is above " + mm(max_area) +
                                              " mm^2 (3 x nozzle diameter squared)");
            else if (flow > m_opt.material.max_volumetric_flow_mm3_per_s)
                report(Rule::FlowTooHigh,
                       "volumetric flow " + format_fixed(flow, 1) +
                           " mm^3/s is above the material's " +
                           format_fixed(m_opt.material.max_volumetric_flow_mm3_per_s, 1) +
                           " mm^3/s");
            st.extrusion_bbox.expand({mx0, my0});
            st.extrusion_bbox.expand({mx, my});
        } else if (L > 1e-9) {
            st.travel_bbox.expand({mx0, my0});
            st.travel_bbox.expand({mx, my});
        }
        if (!extruding && (xy || de < 0)) { // travel or retraction ends the extrusion path
            ++m_path;
            m_path_s = 0;
        }
        if (L > 1e-9) {
            st.z_min = std::min(st.z_min, mz);
            st.z_max = std::max(st.z_max, mz);
        }
        // Moves outside the machine are E002 already: they are neither checked nor modelled,
        // which also keeps the deposit model bounded by the machine's volume.
        bool inside = m_pr.limit_x.contains(mx0) && m_pr.limit_x.contains(mx) &&
                      m_pr.limit_y.contains(my0) && m_pr.limit_y.contains(my) &&
                      m_pr.limit_z.contains(mz0, 1.0) && m_pr.limit_z.contains(mz, 1.0);
        if (L > 1e-9 && inside)
            check_deposits(mx0, my0, mz0, mx, my, mz, extruding);
        if (extruding)
            m_body_self_path = m_path;
        else if (xy)
            m_body_self_path = NO_PATH;
        if (extruding && inside) {
            double area = de * m_flow_mult * m_af / L;
            // Modelled width: a round strand of the same cross-section, at most 2 mm (absurd
            // extrusions are W003 already and must not make the model huge).
            float hw = static_cast<float>(std::min(1.0, std::sqrt(4 * area / PI) / 2));
            m_path_s += L;
            m_max_top = std::max(m_max_top, std::max(mz0, mz));
            m_deposits.add(
                {static_cast<float>(mx0), static_cast<float>(my0), static_cast<float>(mz0),
                 static_cast<float>(mx), static_cast<float>(my), static_cast<float>(mz), hw,
                 static_cast<std::uint32_t>(std::min<std::uint64_t>(m_line, 0xffffffffu)), m_path,
                 static_cast<float>(m_path_s)});
            if (mz > m_last_prune_z + 1.0) { // a layer or more higher: drop what lies far below
                m_last_prune_z = mz;
                m_rep.stats.deposits_pruned += m_deposits.prune_below(mz);
            }
        }
        if (L > 1e-9 || de != 0) {
            ++m_role_stats[m_role].moves;
            m_planner.add({mx, my, mz}, de, fe, m_role);
        }
        m_x = tx;
        m_y = ty;
        m_z = tz;
    }

    /// The nozzle tip must stay at or above every deposit it passes over; a travel that only
    /// touches printed strands without retraction is a warning, and so is the nozzle's body
    /// (tip and cone, from the printer) touching a deposit beside it (W006).
    void check_deposits(double ax, double ay, double az, double bx, double by, double bz,
                        bool extruding) {
        if (std::abs(bx - ax) + std::abs(by - ay) < 1e-9 && bz >= az)
            return; // straight up cannot hit anything
        // Nothing can be hit from at or above the highest deposit top; a travel there can
        // only graze (W005) when it is not retracted.
        double tip_min = std::min(az, bz);
        bool may_pass_through = tip_min < m_max_top - CONTACT_TOL;
        bool may_graze = !extruding && m_retracted <= 0 && tip_min < m_max_top + CONTACT_TOL;
        if (!may_pass_through && !may_graze)
            return;
        // The body reaches out to the cone's radius at the highest deposit's top.
        const double pad = may_pass_through
                               ? std::min(50.0, m_body.r_tip + (m_max_top - tip_min) * m_body.tan_a)
                               : 0.0;
        bool reported_touch = false, reported_body = false;
        std::uint64_t my_line = m_line;
        m_deposits.query(ax, ay, bx, by, tip_min - CONTACT_TOL, pad, [&](const Deposit& d) {
            if (d.line == static_cast<std::uint32_t>(my_line))
                return false;
            if (std::max(d.az, d.bz) < tip_min - CONTACT_TOL)
                return false; // entirely below the nozzle
            if (d.path == m_path &&
                m_path_s - d.path_s < std::max(SELF_PATH_MM, 4.0 * d.half_width))
                return false;
            double s, t, dist;
            closest(ax, ay, bx, by, d.ax, d.ay, d.bx, d.by, s, t, dist);
            double tip = az + s * (bz - az);
            double top = d.az + t * (d.bz - d.az);
            if (dist <= d.half_width) {
                // A move that merely continues from the deposit's end point shares that point.
                bool shares_end =
                    (std::abs(ax - d.bx) < 1e-4 && std::abs(ay - d.by) < 1e-4 && s < 1e-9);
                if (shares_end)
                    return false;
                if (tip < top - CONTACT_TOL) {
                    report(Rule::NozzleThroughDeposit,
                           std::string(extruding ? "extrusion" : "travel") + " at X" +
                               mm(ax + s * (bx - ax)) + " Y" + mm(ay + s * (by - ay)) +
                               " passes through material printed at line " +
                               std::to_string(d.line) + ": nozzle at Z" + mm(tip) +
                               ", deposit top Z" + mm(top));
                    return true; // one finding per move
                } else if (!extruding && !reported_touch && m_retracted <= 0 &&
                           tip < top + CONTACT_TOL &&
                           std::abs(bx - ax) + std::abs(by - ay) > 1e-9) {
                    report(Rule::TravelOverPrint,
                           "travel over the strand printed at line " + std::to_string(d.line) +
                               " without retraction or lift (nozzle at its top, Z" + mm(tip) + ")");
                    reported_touch = true;
                }
            }
            if (!reported_body && d.path != m_path && d.path != m_body_self_path)
                reported_body = check_body(ax, ay, az, bx, by, bz, s, d);
            return false;
        });
    }

    /// The nozzle's body against one deposit (a round bead of its half width below its top),
    /// at the move's two ends and at its closest approach; reports W006 at the first contact.
    bool check_body(double ax, double ay, double az, double bx, double by, double bz, double s_near,
                    const Deposit& d) {
        for (double s : {s_near, 0.0, 1.0}) {
            double px = ax + s * (bx - ax), py = ay + s * (by - ay), pz = az + s * (bz - az);
            double t, u, r;
            closest(px, py, px, py, d.ax, d.ay, d.bx, d.by, u, t, r);
            double top = d.az + t * (d.bz - d.az);
            if (top < pz + CONTACT_TOL)
                continue;
            double gap = m_body.distance(r, top - d.half_width - pz) - d.half_width;
            if (gap < -CONTACT_TOL) {
                report(Rule::NozzleBodyContact,
                       "the nozzle's body at X" + mm(px) + " Y" + mm(py) + " Z" + mm(pz) +
                           " touches material printed at line " + std::to_string(d.line) +
                           " (top Z" + mm(top) + ", " + mm(r) + " mm from the nozzle's axis; " +
                           mm(-gap) + " mm deep; tip " + mm(2 * m_body.r_tip) +
                           " mm across, cone " + format_number(m_pr.nozzle_cone_half_angle_deg, 1) +
                           " degrees)");
                return true;
            }
        }
        return false;
    }

    // ---- M commands ----
    void mcmd(const GcodeLine& g) {
        switch (g.code) {
        case 82:
            m_e_declared = true;
            m_rel_e = false;
            break;
        case 83:
            m_e_declared = true;
            m_rel_e = true;
            break;
        case 104:
        case 109:
            nozzle(g);
            break;
        case 140:
        case 190:
            bed(g);
            break;
        case 106:
            m_fan = g.has('S') ? g.get('S') : 255;
            break;
        case 107:
            m_fan = 0;
            break;
        case 17:
            m_motors_on = true;
            break;
        case 18:
        case 84:
            // All motors, or X and Y (Prusa's MK4 / CORE One end with "M84 X Y E", keeping Z
            // holding the bed); "M84 E" alone only rests the extruder.
            if (!(g.has('X') || g.has('Y') || g.has('Z') || g.has('E')) || g.has('X') || g.has('Y'))
                m_motors_on = false;
            break;
        case 201:
            for (int a = 0; a < 4; ++a)
                if (g.has("XYZE"[a]) && g.get("XYZE"[a]) > 0)
                    m_limits.max_accel[a] = g.get("XYZE"[a]);
            replan_limits();
            break;
        case 203:
            for (int a = 0; a < 4; ++a)
                if (g.has("XYZE"[a]) && g.get("XYZE"[a]) > 0)
                    m_limits.max_feed[a] = g.get("XYZE"[a]);
            replan_limits();
            break;
        case 204:
            if (g.has('S') && g.get('S') > 0)
                m_limits.accel_extruding = m_limits.accel_travel = g.get('S');
            if (g.has('P') && g.get('P') > 0)
                m_limits.accel_extruding = g.get('P');
            if (g.has('R') && g.get('R') > 0)
                m_limits.accel_retract = g.get('R');
            if (g.has('T') && g.get('T') > 0)
                m_limits.accel_travel = g.get('T');
            replan_limits();
            break;
        case 205:
            for (int a = 0; a < 4; ++a)
                if (g.has("XYZE"[a]) && g.get("XYZE"[a]) >= 0)
                    m_limits.jerk[a] = g.get("XYZE"[a]);
            replan_limits();
            break;
        case 220:
            if (g.has('S') && g.get('S') > 0)
                m_feed_mult = g.get('S') / 100.0;
            break;
        case 221:
            if (g.has('S') && g.get('S') > 0)
                m_flow_mult = g.get('S') / 100.0;
            break;
        case 302:
            // M302 S<t> moves the cold-extrusion limit (Prusa's Buddy profiles lower it to
            // 155 C to retract at the 170 C probing temperature); S below 150, P1 or no value
            // switch the protection off in effect.
            if (g.has('S') && !g.has('P') && g.get('S') >= MIN_SAFE_COLD_LIMIT_C)
                m_cold_limit = g.get('S');
            else
                report(Rule::ChangesFirmwareSettings,
                       "M302 allows cold extrusion: it changes a firmware safety setting");
            break;
        case 500:
            report(Rule::ChangesFirmwareSettings, "M500 stores settings in the printer's EEPROM");
            break;
        case 502:
            report(Rule::ChangesFirmwareSettings,
                   "M502 resets the printer's settings to factory defaults");
            break;
        case 862:
            printer_check(g);
            break;
        default:
            break;
        }
    }

    void replan_limits() {
        // New limits apply to moves after this line; finish the buffered ones with the old ones.
        m_planner.stop();
        MotionPlanner fresh(m_limits, m_planner.position(),
                            [this](std::size_t tag, double s) { on_time(tag, s); });
        double done = m_planner.total_s();
        m_planner = std::move(fresh);
        m_time_offset += done;
    }
    double m_time_offset = 0; // planner time before the last change of limits

    void nozzle(const GcodeLine& g) {
        double t = g.has('S') ? g.get('S') : g.has('R') ? g.get('R') : m_nozzle_target;
        if (t > m_pr.max_nozzle_temp_c)
            report(Rule::TemperatureTooHigh, "nozzle temperature " + format_fixed(t, 0) +
                                                 " C is above the printer's maximum " +
                                                 format_fixed(m_pr.max_nozzle_temp_c, 0) + " C");
        m_nozzle_target = t;
        m_nozzle_line = m_line;
        if (g.code == 109) {
            m_planner.stop();
            m_rep.stats.heating_s += std::max(0.0, t - m_nozzle_temp) / m_pr.nozzle_heating_c_per_s;
            m_nozzle_temp = t;
            m_nozzle_waited = t >= m_cold_limit;
            if (m_nozzle_waited)
                m_reported_cold = false;
        } else if (t < m_cold_limit) {
            m_nozzle_waited = false;
        }
    }

    /// W001, once per temperature, at the line that set it: printing (not probing: Prusa's
    /// profiles probe at 170 C) within 10 C of the printer's cold-extrusion limit, unless the
    /// file's maker chose that temperature on purpose (LintOptions::deliberate_nozzle_temp_c).
    void check_near_cold() {
        const double t = m_nozzle_target, lo = m_pr.min_extrusion_temp_c;
        if (t < lo || t >= lo + NEAR_COLD_BAND_C)
            return;
        if (m_opt.deliberate_nozzle_temp_c > 0 &&
            std::abs(t - m_opt.deliberate_nozzle_temp_c) < 0.5)
            return;
        if (!m_warned_temps.insert(std::lround(t)).second)
            return;
        report_at(m_nozzle_line, Rule::NearColdExtrusion,
                  "nozzle at " + format_fixed(t, 0) +
                      " C is within 10 C of the cold-extrusion limit (" + format_fixed(lo, 0) +
                      " C); it prints (the PDW paper uses 180 C for PLA) but a low-reading "
                      "thermistor or a draft can stop extrusion");
    }
    std::uint64_t m_nozzle_line = 0; // line of the last nozzle temperature command

    void bed(const GcodeLine& g) {
        double t = g.has('S') ? g.get('S') : g.has('R') ? g.get('R') : m_bed_target;
        if (t > m_pr.max_bed_temp_c)
            report(Rule::TemperatureTooHigh, "bed temperature " + format_fixed(t, 0) +
                                                 " C is above the printer's maximum " +
                                                 format_fixed(m_pr.max_bed_temp_c, 0) + " C");
        m_bed_target = t;
        if (g.code == 190) {
            m_planner.stop();
            m_rep.stats.heating_s += std::max(0.0, t - m_bed_temp) / m_pr.bed_heating_c_per_s;
            m_bed_temp = t;
        }
    }

    void printer_check(const GcodeLine& g) {
        if (g.subcode == 3 && !m_pr.model.empty()) {
            std::string model(g.string_arg);
            if (!model.empty() && model != m_pr.model)
                report(Rule::PrinterCheckMismatch,
                       "M862.3 expects printer \"" + model + "\" but the preset is " + m_pr.name +
                           " (\"" + m_pr.model + "\"): the printer will refuse or warn");
        } else if (g.subcode == 1 && g.has('P')) {
            if (std::abs(g.get('P') - m_pr.nozzle_diameter_mm) > 1e-3)
                report(Rule::PrinterCheckMismatch, "M862.1 expects a " + mm(g.get('P')) +
                                                       " mm nozzle but the preset has " +
                                                       mm(m_pr.nozzle_diameter_mm) + " mm");
        }
    }
};

} // namespace

LintReport lint_stream(std::istream& in, const LintOptions& options) {
    Linter linter(options);
    GcodeReader reader([&](const GcodeLine& g) { linter.line(g); },
                       [&](const ReadIssue& i) { linter.issue(i); });
    std::vector<char> buf(1 << 16);
    while (in) {
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        std::streamsize n = in.gcount();
        if (n <= 0)
            break;
        reader.feed(buf.data(), static_cast<std::size_t>(n));
    }
    reader.finish();
    LintReport r = linter.finish(reader.lines(), reader.bytes());
    r.printer = options.printer.name;
    r.material = options.material.name;
    std::stable_sort(r.diagnostics.begin(), r.diagnostics.end(),
                     [](const Diagnostic& a, const Diagnostic& b) { return a.line < b.line; });
    return r;
}

namespace {
LintReport refuse_empty(LintReport r, const std::string& path) {
    if (r.stats.bytes == 0)
        throw InputError(path == "-" ? "standard input" : path, "",
                         "is empty: there is no G-code to check");
    return r;
}
} // namespace

FileOrigin read_file_origin(std::string_view head) {
    FileOrigin o;
    std::size_t pos = 0;
    auto field = [](std::string_view line, std::string_view key) -> std::string {
        std::size_t at = line.find(key);
        if (at == std::string_view::npos)
            return "";
        std::string_view v = line.substr(at + key.size());
        v = v.substr(0, v.find(';'));
        while (!v.empty() && (v.back() == ' ' || v.back() == '\r'))
            v.remove_suffix(1);
        while (!v.empty() && v.front() == ' ')
            v.remove_prefix(1);
        return std::string(v);
    };
    while (pos < head.size()) {
        std::size_t nl = head.find('\n', pos);
        std::string_view line =
            head.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
        pos = nl == std::string_view::npos ? head.size() : nl + 1;
        if (line.rfind("; generated by pdwcam", 0) == 0)
            o.pdwcam = true;
        else if (o.pdwcam && o.printer.empty() && line.rfind("; printer: ", 0) == 0) {
            o.printer = field(line, "; printer: ");
            o.material = field(line, "; material: ");
        } else if (o.model.empty() && line.rfind("M862.3", 0) == 0) {
            std::size_t q = line.find('"');
            std::size_t q2 = q == std::string_view::npos ? q : line.find('"', q + 1);
            if (q2 != std::string_view::npos)
                o.model = std::string(line.substr(q + 1, q2 - q - 1));
        }
    }
    return o;
}

LintReport lint_file(const std::string& path, const LintOptions& options) {
    if (path == "-")
        return refuse_empty(lint_stream(std::cin, options), path);
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw IoError("cannot read " + path + ": is a directory (give a G-code file)");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError("cannot read " + path + ": " + std::strerror(errno));
    note_input(path);
    return refuse_empty(lint_stream(in, options), path);
}

} // namespace pdw::gcode

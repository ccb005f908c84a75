#include "sim/report.hpp"

#include "core/json_output.hpp"
#include "core/output.hpp"
#include "core/svg.hpp"
#include "core/text.hpp"
#include "sim/network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <tuple>

namespace pdw::sim {

namespace {

using ojson = nlohmann::ordered_json;

std::string scientific(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1e", v);
    return b;
}

double round_to(double v, double q) {
    return std::round(v / q) * q;
}
ojson vec(const Vec3& p) {
    return ojson::array({round_to(p.x, 1e-9), round_to(p.y, 1e-9), round_to(p.z, 1e-9)});
}
Vec3 node_pos(const RodNetwork& net, std::size_t i) {
    const auto& q = net.state();
    return {q[3 * i], q[3 * i + 1], q[3 * i + 2]};
}

} // namespace

SimulationScene simulation_scene(const SimulationResult& r) {
    // RodNetwork::loads() is the mutable accessor; the scene only reads it.
    RodNetwork& net = *r.network;
    SimulationScene sc;
    for (const auto& rod : net.rods()) {
        std::vector<Vec3> rest, deformed;
        for (const auto& v : rod.v) {
            rest.push_back(net.vertex_rest_position(rod, v));
            deformed.push_back(net.vertex_position(v));
        }
        sc.rest.push_back(std::move(rest));
        sc.deformed.push_back(std::move(deformed));
        sc.rod_strand.push_back(rod.strand);
    }
    const auto& free = net.free_mask();
    const auto& load = net.loads();
    const bool planar = r.model == "planar";
    for (std::size_t i = 0; i < net.nodes().size(); ++i) {
        const std::size_t d = 3 * i;
        const bool held = !free[d] || !free[d + 1] || (!planar && !free[d + 2]);
        const Vec3 rest = net.nodes()[i].rest, now = node_pos(net, i);
        const bool moved = norm(now - rest) > 1e-9;
        if (held)
            sc.supports.push_back({rest, now, moved});
        const Vec3 f{load[d], load[d + 1], load[d + 2]};
        if (norm(f) > 0)
            sc.loads.push_back({now, f});
        sc.node_condition.push_back(held ? (moved ? 2 : 1) : norm(f) > 0 ? 3 : 0);
    }
    return sc;
}

std::string simulation_json(const SimulationResult& r, const std::string& design_name) {
    const RodNetwork& net = *r.network;
    ojson j;
    j["pdwcam_output"] = {{"kind", "simulation"}, {"version", OUTPUT_VERSION}};
    j["design"] = design_name;
    j["converged"] = r.converged;
    j["reason"] = r.reason;
    j["model"] = {{"kind", r.model},          {"why", r.model_reason},
                  {"dofs", r.dofs},           {"free_dofs", r.free_dofs},
                  {"nodes", r.nodes},         {"edges", r.edges},
                  {"fused_joints", r.joints}, {"sliding_coordinates", r.slides},
                  {"ordering", r.ordering}};
    ojson energy = ojson::object();
    for (int t = 0; t < TERM_COUNT; ++t)
        energy[std::string(to_string(static_cast<Term>(t))) + "_N_mm"] = r.energy[t];
    j["energy"] = energy;
    ojson steps = ojson::array();
    // A failed step can end where the forces are not finite (a strand folded onto itself):
    // that residual is null, never a NaN.
    auto residual = [](double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); };
    for (const auto& s : r.steps) {
        ojson history = ojson::array();
        for (double v : s.newton.residual_history)
            history.push_back(residual(v));
        steps.push_back({{"load_factor", s.load_factor},
                         {"converged", s.newton.converged},
                         {"iterations", s.newton.iterations},
                         {"residual_N", residual(s.newton.residual)},
                         {"residuals_N", history},
                         {"regularized_iterations", s.newton.regularized_steps},
                         {"chord_iterations", s.newton.chord_steps},
                         {"factorizations", s.newton.factorizations},
                         {"perturbations", s.newton.perturbations},
                         {"predictor", to_string(s.predictor)},
                         {"reason", s.newton.reason}});
    }
    j["steps"] = steps;
    ojson sliding = ojson::array();
    for (const auto& s : r.sliding)
        sliding.push_back({{"crossing", s.crossing_id},
                           {"strand", s.strand},
                           {"sliding_mm", round_to(s.amount_mm, 1e-9)}});
    j["sliding"] = sliding;
    ojson reactions = ojson::array();
    for (const auto& re : r.reactions)
        reactions.push_back({{"where", re.json_path}, {"force_N", vec(re.force_n)}});
    j["reactions"] = reactions;
    j["max_displacement_mm"] = r.max_displacement_mm;
    ojson nodes = ojson::array();
    const auto& g = net.graph();
    for (std::size_t i = 0; i < net.nodes().size(); ++i) {
        const Node& n = net.nodes()[i];
        ojson o;
        if (n.crossing >= 0)
            o["crossing"] = g.crossings[n.crossing].id;
        else {
            o["strand"] = g.strands[n.strand].id;
            o["s_mm"] = round_to(n.s, 1e-9);
        }
        o["rest_mm"] = vec(n.rest);
        o["deformed_mm"] = vec(node_pos(net, i));
        nodes.push_back(o);
    }
    j["nodes"] = nodes;
    scrub_negative_zero(j);
    return j.dump(1) + "\n";
}

namespace {

/// Viridis (5 stops), as the HTML report colours displacement.
std::string viridis_hex(double t) {
    static const double stops[5][3] = {{0.267, 0.005, 0.329},
                                       {0.229, 0.322, 0.546},
                                       {0.128, 0.567, 0.551},
                                       {0.369, 0.789, 0.383},
                                       {0.993, 0.906, 0.144}};
    t = std::clamp(t, 0.0, 1.0) * 4;
    const int i = std::min(3, static_cast<int>(t));
    const double f = t - i;
    char out[8];
    int rgb[3];
    for (int k = 0; k < 3; ++k)
        rgb[k] = static_cast<int>(
            std::lround(255 * (stops[i][k] + f * (stops[i + 1][k] - stops[i][k]))));
    std::snprintf(out, sizeof out, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
    return out;
}

} // namespace

std::string simulation_svg(const SimulationResult& r, const std::string& title) {
    // Top view (x, y); below it the front view (x, z); right of it the side view (z, y). The
    // deformed rods are coloured by displacement, over the rest shape in grey; supports and
    // loads are marked in the top view.
    const SimulationScene p = simulation_scene(r);
    Box2 top = Box2::empty();
    double zmin = 0, zmax = 0;
    for (const auto* set : {&p.rest, &p.deformed})
        for (const auto& line : *set)
            for (const auto& v : line) {
                top.expand({v.x, v.y});
                zmin = std::min(zmin, v.z);
                zmax = std::max(zmax, v.z);
            }
    const double size = std::max({top.x_max - top.x_min, top.y_max - top.y_min, 1.0});
    const double gap = 0.12 * size, font = 0.03 * size;
    // The side view is at least as wide as its label (a planar result has no height).
    const double side_w = std::max(zmax - zmin, 7 * font);
    const double front_base = top.y_min - gap - zmax; // z -> front_base + z
    const double side_base = top.x_max + gap - zmin;  // z -> side_base + z
    const double legend_h = 4.5 * font;
    Box2 view{top.x_min - gap / 2, front_base + zmin - gap / 2 - legend_h,
              side_base + zmin + side_w + gap / 2, top.y_max + gap};
    const double w = view.x_max - view.x_min;
    SvgWriter svg(view, std::clamp(1000.0 / w, 2.0, 40.0));
    svg.title(title);
    svg.text({top.x_min, top.y_max + 0.55 * gap}, title, 1.2 * font, "#000", "start");
    svg.text({top.x_min, top.y_max + 0.2 * gap}, "top (x, y)", font, "#333", "start");
    svg.text({top.x_min, top.y_min - 0.45 * gap}, "front (x, z)", font, "#333", "start");
    svg.text({side_base + zmin, top.y_max + 0.2 * gap}, "side (z, y)", font, "#333", "start");
    const double lw = std::max(0.3, 0.006 * size);
    const double umax = std::max(r.max_displacement_mm, 1e-12);
    auto views = [&](const Vec3& v) {
        return std::array<Vec2, 3>{Vec2{v.x, v.y}, Vec2{v.x, front_base + v.z},
                                   Vec2{side_base + v.z, v.y}};
    };
    for (const auto& line : p.rest) {
        std::array<std::vector<Vec2>, 3> pts;
        for (const auto& v : line) {
            const auto q = views(v);
            for (int k = 0; k < 3; ++k)
                pts[k].push_back(q[k]);
        }
        for (const auto& pl : pts)
            svg.polyline(pl, "#c8c8c8", 1.4 * lw);
    }
    // Deformed: one line per edge, coloured by the mean displacement of its ends.
    for (std::size_t i = 0; i < p.deformed.size(); ++i)
        for (std::size_t k = 0; k + 1 < p.deformed[i].size(); ++k) {
            const double u = 0.5 * (norm(p.deformed[i][k] - p.rest[i][k]) +
                                    norm(p.deformed[i][k + 1] - p.rest[i][k + 1]));
            const std::string colour = viridis_hex(u / umax);
            const auto a = views(p.deformed[i][k]), b = views(p.deformed[i][k + 1]);
            for (int v = 0; v < 3; ++v)
                svg.line(a[v], b[v], colour, lw, "stroke-linecap=\"round\"");
        }
    for (const auto& s : p.supports)
        svg.circle({s.deformed.x, s.deformed.y}, 1.6 * lw, s.moved ? "#7f1a99" : "#000000");
    double fmax = 0;
    for (const auto& l : p.loads)
        fmax = std::max(fmax, norm(Vec2{l.force_n.x, l.force_n.y}));
    for (const auto& l : p.loads) {
        const Vec2 f{l.force_n.x, l.force_n.y};
        const double mag = norm(f);
        if (!(mag > 0))
            continue; // an out-of-plane load shows in the front and side views' motion
        const Vec2 d = (1.0 / mag) * f, n{-d.y, d.x};
        const double len = 0.08 * size * (0.5 + 0.5 * mag / fmax);
        const Vec2 tip{l.at.x, l.at.y}, tail = tip - len * d;
        svg.line(tail, tip, "#d02020", lw);
        svg.line(tip, tip - 0.3 * len * d + 0.15 * len * n, "#d02020", lw);
        svg.line(tip, tip - 0.3 * len * d - 0.15 * len * n, "#d02020", lw);
    }
    // Legend: colour bar of the displacement, markers, scale bar.
    const double ly = view.y_min + 2.6 * font;
    const double bar_w = std::min(0.4 * size, 30 * font);
    const Vec2 bar0{view.x_min + font, ly};
    for (int k = 0; k < 24; ++k)
        svg.line(bar0 + Vec2{bar_w * k / 24, 0}, bar0 + Vec2{bar_w * (k + 1) / 24, 0},
                 viridis_hex((k + 0.5) / 24), 0.8 * font);
    svg.text(bar0 + Vec2{0, 0.8 * font}, "displacement 0", 0.8 * font, "#333", "start");
    svg.text(bar0 + Vec2{bar_w, 0.8 * font}, format_fixed(r.max_displacement_mm, 3) + " mm",
             0.8 * font, "#333", "end");
    const Vec2 keys = bar0 + Vec2{bar_w + 2 * font, 0};
    svg.circle(keys, 0.35 * font, "#000000");
    svg.text(keys + Vec2{0.7 * font, -0.3 * font}, "support", 0.8 * font, "#333", "start");
    svg.circle(keys + Vec2{6 * font, 0}, 0.35 * font, "#7f1a99");
    svg.text(keys + Vec2{6.7 * font, -0.3 * font}, "pulled", 0.8 * font, "#333", "start");
    svg.line(keys + Vec2{11 * font, 0}, keys + Vec2{13 * font, 0}, "#d02020", 0.15 * font);
    svg.text(keys + Vec2{13.5 * font, -0.3 * font}, "load", 0.8 * font, "#333", "start");
    svg.text(keys + Vec2{17 * font, -0.3 * font}, "rest: grey", 0.8 * font, "#333", "start");
    svg.scale_bar(bar0 + Vec2{0, -2 * font}, std::min(0.3 * size, bar_w), 0.7 * font);
    return svg.str();
}

namespace {

/// Puts one of a result's step states into its network for as long as it lives.
class StepStateGuard {
  public:
    StepStateGuard(const SimulationResult& r, int step) : m_net(*r.network) {
        if (step < 0)
            return;
        const auto& st = r.step_states.at(static_cast<std::size_t>(step));
        m_saved = m_net.snapshot();
        m_load_saved = m_net.loads();
        m_net.restore({st.q, st.ref_t, st.ref_d1, st.joints});
        // The dead loads of that step: the final ones scaled to its load factor.
        const double f = r.load_reached > 0 ? st.load_factor / r.load_reached : 0;
        for (double& l : m_net.loads())
            l *= f;
        m_active = true;
    }
    ~StepStateGuard() {
        if (!m_active)
            return;
        m_net.restore(m_saved);
        m_net.loads() = m_load_saved;
    }
    StepStateGuard(const StepStateGuard&) = delete;
    StepStateGuard& operator=(const StepStateGuard&) = delete;

  private:
    RodNetwork& m_net;
    RodNetwork::Snapshot m_saved;
    std::vector<double> m_load_saved;
    bool m_active = false;
};

/// A VTK XML String array: each string as its character codes, each ended by 0.
std::string vtk_strings(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& text : v) {
        for (unsigned char c : single_line(text))
            s += std::to_string(static_cast<int>(c)) + " ";
        s += "0\n";
    }
    return s;
}

} // namespace

std::string simulation_vtp(const SimulationResult& r, int step) {
    const StepStateGuard guard(r, step);
    RodNetwork& net = *r.network; // loads() is the mutable accessor; only read here
    const SimulationScene p = simulation_scene(r);
    const auto& g = net.graph();
    std::size_t npts = 0, ncells = 0;
    for (const auto& l : p.deformed) {
        npts += l.size();
        ncells += l.empty() ? 0 : l.size() - 1;
    }
    // Per vertex: its crossing (id, 0 if none), the crossing's type (0 none, 1 fused, 2 sliding),
    // the slide there (mm), the boundary condition (0 free, 1 support, 2 pulled, 3 loaded) and
    // the dead load (N).
    std::vector<int> crossing, type, bc;
    std::vector<double> slide;
    std::vector<Vec3> load;
    std::vector<double> slide_of_crossing(g.crossings.size(), 0.0);
    for (std::size_t s = 0; s < net.slides().size(); ++s)
        slide_of_crossing[static_cast<std::size_t>(net.slides()[s].crossing)] =
            net.state()[static_cast<std::size_t>(net.dof_slide(static_cast<int>(s)))];
    const auto& loads = net.loads();
    for (const auto& rod : net.rods())
        for (const auto& v : rod.v) {
            const Node& n = net.nodes()[static_cast<std::size_t>(v.node)];
            crossing.push_back(n.crossing >= 0 ? g.crossings[n.crossing].id : 0);
            type.push_back(n.crossing < 0                                                  ? 0
                           : g.crossings[n.crossing].type == design::ConnectionType::Fused ? 1
                                                                                           : 2);
            slide.push_back(n.crossing >= 0 ? slide_of_crossing[n.crossing] : 0.0);
            const std::size_t d = 3 * static_cast<std::size_t>(v.node);
            load.push_back({loads[d], loads[d + 1], loads[d + 2]});
            bc.push_back(p.node_condition[static_cast<std::size_t>(v.node)]);
        }
    const std::vector<double> energy = net.edge_energies();
    std::string s;
    s += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<PolyData>\n";
    // Field data: the strands' names by index (cell data "strand"), the load factor.
    std::vector<std::string> names;
    for (const auto& st : g.strands)
        names.push_back(st.id);
    s += "<FieldData>\n<DataArray type=\"String\" Name=\"strand_names\" NumberOfTuples=\"" +
         std::to_string(names.size()) + "\" format=\"ascii\">\n" + vtk_strings(names) +
         "</DataArray>\n<DataArray type=\"Float64\" Name=\"load_factor\" NumberOfTuples=\"1\" "
         "format=\"ascii\">\n";
    append_fixed(
        s, step < 0 ? r.load_reached : r.step_states[static_cast<std::size_t>(step)].load_factor,
        6);
    s += "\n</DataArray>\n</FieldData>\n";
    s += "<Piece NumberOfPoints=\"" + std::to_string(npts) + "\" NumberOfLines=\"" +
         std::to_string(ncells) +
         "\">\n<Points>\n<DataArray type=\"Float64\" "
         "NumberOfComponents=\"3\" format=\"ascii\">\n";
    auto put = [&](const Vec3& v) {
        append_fixed(s, v.x, 6);
        s += ' ';
        append_fixed(s, v.y, 6);
        s += ' ';
        append_fixed(s, v.z, 6);
        s += '\n';
    };
    auto ints = [&](const char* name, const std::vector<int>& v) {
        s += std::string("<DataArray type=\"Int32\" Name=\"") + name + "\" format=\"ascii\">\n";
        for (int x : v)
            s += std::to_string(x) + "\n";
        s += "</DataArray>\n";
    };
    auto reals = [&](const char* name, const std::vector<double>& v) {
        s += std::string("<DataArray type=\"Float64\" Name=\"") + name + "\" format=\"ascii\">\n";
        for (double x : v) {
            append_fixed(s, x, 9);
            s += '\n';
        }
        s += "</DataArray>\n";
    };
    for (const auto& l : p.deformed)
        for (const auto& v : l)
            put(v);
    s += "</DataArray>\n</Points>\n<PointData Vectors=\"displacement_mm\" "
         "Scalars=\"boundary_condition\">\n"
         "<DataArray type=\"Float64\" Name=\"displacement_mm\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
    for (std::size_t i = 0; i < p.deformed.size(); ++i)
        for (std::size_t k = 0; k < p.deformed[i].size(); ++k)
            put(p.deformed[i][k] - p.rest[i][k]);
    s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"rest_mm\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
    for (const auto& l : p.rest)
        for (const auto& v : l)
            put(v);
    s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"load_N\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
    for (const auto& f : load)
        put(f);
    s += "</DataArray>\n";
    ints("crossing", crossing);
    ints("crossing_type", type); // 0 none, 1 fused, 2 sliding
    reals("slide_mm", slide);
    ints("boundary_condition", bc); // 0 free, 1 support, 2 pulled, 3 loaded
    s += "</PointData>\n<CellData Scalars=\"strand\">\n";
    // One cell per edge: its strand, rod and elastic energy (and energy per length).
    std::vector<int> cell_strand, cell_rod;
    std::vector<double> cell_energy, cell_density;
    for (std::size_t ri = 0; ri < net.rods().size(); ++ri) {
        const Rod& rod = net.rods()[ri];
        for (std::size_t k = 0; k + 1 < rod.v.size(); ++k) {
            cell_strand.push_back(rod.strand);
            cell_rod.push_back(static_cast<int>(ri));
            const double e = energy[static_cast<std::size_t>(rod.first_edge) + k];
            const double len = norm(p.deformed[ri][k + 1] - p.deformed[ri][k]);
            cell_energy.push_back(e);
            cell_density.push_back(len > 0 ? e / len : 0.0);
        }
    }
    ints("strand", cell_strand);
    ints("rod", cell_rod);
    reals("energy_N_mm", cell_energy);
    reals("energy_per_length_N", cell_density);
    s += "</CellData>\n<Lines>\n<DataArray type=\"Int32\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
    std::size_t base = 0;
    for (const auto& l : p.deformed) {
        for (std::size_t k = 0; k + 1 < l.size(); ++k)
            s += std::to_string(base + k) + " " + std::to_string(base + k + 1) + "\n";
        base += l.size();
    }
    s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t c = 1; c <= ncells; ++c)
        s += std::to_string(2 * c) + "\n";
    s += "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    return s;
}

std::string simulation_pvd(const SimulationResult& r, const std::vector<std::string>& vtp_files) {
    std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                    "byte_order=\"LittleEndian\">\n<Collection>\n";
    for (std::size_t i = 0; i < vtp_files.size() && i < r.step_states.size(); ++i) {
        s += "<DataSet timestep=\"";
        append_fixed(s, r.step_states[i].load_factor, 6);
        s += "\" part=\"0\" file=\"" + xml_escape(vtp_files[i]) + "\"/>\n";
    }
    s += "</Collection>\n</VTKFile>\n";
    return s;
}

std::string simulation_summary(const SimulationResult& r) {
    int iters = 0, regularized = 0, chords = 0;
    for (const auto& s : r.steps) {
        iters += s.newton.iterations;
        regularized += s.newton.regularized_steps;
        chords += s.newton.chord_steps;
    }
    double total = 0;
    for (double e : r.energy)
        total += e;
    std::string out;
    out += "model: " + r.model + " (" + r.model_reason + ")\n";
    out += "  " + std::to_string(r.free_dofs) + " free DoFs of " + std::to_string(r.dofs) + ": " +
           std::to_string(r.nodes) + " nodes, " + std::to_string(r.edges) + " edges, " +
           std::to_string(r.joints) + " fused joints, " + std::to_string(r.slides) +
           " sliding coordinates; edges up to " + format_number(r.max_edge_mm, 3) + " mm" +
           (r.max_edge_auto ? " (chosen from the links between crossings; set "
                              "\"max_edge_mm\" to refine)"
                            : "") +
           "\n";
    out +=
        "  " + std::to_string(r.steps.size()) + " load steps, " + std::to_string(iters) +
        " Newton iterations (" + std::to_string(regularized) + " regularised" +
        (chords > 0 ? ", " + std::to_string(chords) + " chord steps" : std::string()) +
        "), residual " +
        (r.steps.empty() ? std::string("-") : scientific(r.steps.back().newton.residual) + " N") +
        ", " + format_fixed(r.seconds, 2) + " s\n";
    if (r.converged) {
        out += "  max displacement " + format_fixed(r.max_displacement_mm, 3) +
               " mm, elastic energy " +
               format_fixed(total - r.energy[static_cast<int>(Term::External)], 4) + " N mm";
        double smax = 0;
        for (const auto& s : r.sliding)
            smax = std::max(smax, std::abs(s.amount_mm));
        if (!r.sliding.empty())
            out += ", largest slide " + format_fixed(smax, 3) + " mm";
        out += "\n";
        for (const auto& re : r.reactions)
            out += "  reaction at " + re.json_path + ": (" + format_fixed(re.force_n.x, 4) + ", " +
                   format_fixed(re.force_n.y, 4) + ", " + format_fixed(re.force_n.z, 4) + ") N\n";
    } else {
        out += "  did not converge: " + r.reason + "\n";
    }
    return out;
}

std::string homogenization_json(const HomogenizationResult& r, const std::string& design_name) {
    ojson j;
    j["pdwcam_output"] = {{"kind", "preview"}, {"version", OUTPUT_VERSION}};
    j["design"] = design_name;
    j["unit_cell"] = {{"description", r.cell.description()},
                      {"kind", r.cell.kind},
                      {"lattice_cells", {r.cell.columns, r.cell.rows}},
                      {"a1_mm", {r.cell.a1.x, r.cell.a1.y}},
                      {"a2_mm", {r.cell.a2.x, r.cell.a2.y}},
                      {"area_mm2", r.cell_area_mm2}};
    j["strain"] = r.strain;
    j["strain_kind"] = r.strain == 0 ? "small (tangent)" : "finite";
    if (r.strain != 0)
        j["cell_bc"] = to_string(r.kinematics);
    j["model"] = {
        {"kind", r.model}, {"why", r.model_reason}, {"dofs", r.dofs}, {"free_dofs", r.free_dofs}};
    if (r.stability_cells > 0) {
        j["model"]["stability_cells"] = r.stability_cells;
        j["model"]["stability_check"] = r.stability_check;
    }
    if (r.strain != 0) {
        j["symmetry"] = {{"maps", r.symmetries}, {"solved_directions", r.solved_directions}};
        j["load_path"] = {{"from_rest_directions", r.rest_directions},
                          {"continued_directions", r.continued_directions()},
                          {"rescued_directions", r.rescued_directions},
                          {"anchor_spacing_deg", r.anchor_spacing_deg},
                          {"branch_tolerance", r.branch_tolerance}};
    }
    j["converged"] = r.converged;
    if (!r.converged)
        j["reason"] = r.reason;
    const bool any = r.converged_count() > 0;
    j["E_min_N_per_mm"] = any ? ojson(r.e_min()) : ojson(nullptr);
    j["E_min_theta_deg"] = any ? ojson(r.theta_of_e_min()) : ojson(nullptr);
    j["E_max_N_per_mm"] = any ? ojson(r.e_max()) : ojson(nullptr);
    j["E_max_theta_deg"] = any ? ojson(r.theta_of_e_max()) : ojson(nullptr);
    j["newton_iterations"] = r.iterations;
    j["mechanism_directions_deg"] = r.mechanisms_deg;
    ojson samples = ojson::array();
    for (const auto& s : r.samples) {
        ojson o = {{"theta_deg", round_to(s.theta_deg, 1e-9)},
                   {"E_N_per_mm", s.converged ? ojson(s.e_n_per_mm) : ojson(nullptr)},
                   {"nu", s.converged ? ojson(s.nu) : ojson(nullptr)}};
        if (r.strain != 0) {
            o["converged"] = s.converged;
            if (s.converged)
                o["shear_over_strain"] = s.shear;
            o["newton_iterations"] = s.iterations;
            o["load_steps"] = s.load_steps;
            o["sliding_limits_engaged"] = s.limits_engaged;
            o["model"] = s.model;
            if (s.model == "3d") {
                o["buckled_mode_cells"] = s.mode_cells;
                o["last_stable_planar_strain"] = s.buckled_at_strain;
                o["planar_E_N_per_mm"] = s.e_planar;
                o["planar_nu"] = s.nu_planar;
            }
            if (!s.converged)
                o["reason"] = s.reason;
            if (s.image_of_deg >= 0)
                o["image_of_theta_deg"] = round_to(s.image_of_deg, 1e-9);
            if (s.continued_from_deg >= 0) {
                o["continued_from_theta_deg"] = round_to(s.continued_from_deg, 1e-9);
                if (s.anchors_deg[0] >= 0)
                    o["anchors_theta_deg"] = {round_to(s.anchors_deg[0], 1e-9),
                                              round_to(s.anchors_deg[1], 1e-9)};
            }
            if (!s.from_rest_failure.empty())
                o["from_rest_failure"] = s.from_rest_failure;
        }
        samples.push_back(o);
    }
    j["samples"] = samples;
    j["time_s"] = r.seconds;
    scrub_negative_zero(j);
    return j.dump(1) + "\n";
}

std::string homogenization_svg(const HomogenizationResult& r, const std::string& title,
                               const PolarOptions& po) {
    // Two polar plots side by side (paper Figs. 4, 6, 8): E(theta) and nu(theta) over the full
    // circle (both have period 180 degrees). nu is drawn as nu - nu_floor with nu_floor =
    // min(0, nu_min) so negative values stay visible; the dashed circle is nu = 0. Rings carry
    // their values; the largest and smallest E and the mechanisms are marked.
    const double R = 40, gap = 34;
    Box2 view{-R - 14, -R - 24, 3 * R + gap + 14, R + 16};
    SvgWriter svg(view, 6);
    svg.title(title);
    const double emax = std::max(r.e_max(), 1e-300), emin = r.e_min();
    double nu_lo = 1e300, nu_hi = -1e300;
    for (const auto& s : r.samples)
        if (s.converged) {
            nu_lo = std::min(nu_lo, s.nu);
            nu_hi = std::max(nu_hi, s.nu);
        }
    if (nu_lo > nu_hi)
        nu_lo = nu_hi = 0;
    const double nu_floor = std::min(0.0, nu_lo), nu_span = std::max(nu_hi - nu_floor, 1e-9);
    // E's radius: linear, or log10 over [emax / 10^decades, emax].
    int decades = 1;
    if (po.log_scale) {
        const double ratio = emin > 0 ? emax / emin : 1e300;
        decades = std::clamp(static_cast<int>(std::ceil(std::log10(std::max(ratio, 10.0)))), 1, 4);
    }
    const double e_floor = emax / std::pow(10.0, decades);
    auto e_radius = [&](double e) {
        if (!po.log_scale)
            return R * std::max(0.0, e) / emax;
        if (e <= e_floor)
            return 0.0;
        return R * std::log10(e / e_floor) / decades;
    };
    auto ring = [&](double cx, double rad, const std::string& colour, double width,
                    const std::string& extra) {
        std::vector<Vec2> pts;
        for (int i = 0; i < 120; ++i)
            pts.push_back(
                {cx + rad * std::cos(2 * PI * i / 120), rad * std::sin(2 * PI * i / 120)});
        svg.polyline(pts, colour, width, true, extra);
    };
    auto axes = [&](double cx) {
        for (int a = 0; a < 180; a += 30) {
            const double t = a * PI / 180;
            svg.line({cx - R * std::cos(t), -R * std::sin(t)},
                     {cx + R * std::cos(t), R * std::sin(t)}, "#dddddd", 0.15);
            svg.text({cx + (R + 5) * std::cos(t), (R + 5) * std::sin(t) - 1},
                     std::to_string(a) + "\u00b0", 2.6, "#777");
        }
    };
    // A ring's value, written along the 75-degree spoke where no curve label sits.
    auto ring_label = [&](double cx, double rad, const std::string& text) {
        const double t = 75 * PI / 180;
        svg.text({cx + rad * std::cos(t) + 0.6, rad * std::sin(t) + 0.6}, text, 2.0, "#999",
                 "start");
    };
    auto curve = [&](double cx, auto radius, const std::string& colour) {
        std::vector<Vec2> pts;
        for (int half = 0; half < 2; ++half)
            for (const auto& s : r.samples) {
                if (!s.converged)
                    continue;
                const double t = s.theta_deg * PI / 180 + half * PI;
                const double rad = radius(s);
                pts.push_back({cx + rad * std::cos(t), rad * std::sin(t)});
            }
        svg.polyline(pts, colour, 0.5, true);
    };
    // E panel.
    if (po.log_scale) {
        for (int k = 1; k <= decades; ++k) {
            ring(0, R * k / decades, "#dddddd", 0.15, "");
            ring_label(0, R * k / decades, format_number(e_floor * std::pow(10.0, k), 3));
        }
    } else {
        for (int k = 1; k <= 4; ++k) {
            ring(0, R * k / 4, "#dddddd", 0.15, "");
            ring_label(0, R * k / 4, format_number(emax * k / 4, 3));
        }
    }
    axes(0);
    curve(
        0, [&](const DirectionSample& s) { return e_radius(s.e_n_per_mm); }, "#1f5fbf");
    // Mechanisms: red arcs just outside the plot over each run of neighbouring mechanism
    // directions (a spoke where one stands alone); the extremes: dots.
    {
        std::vector<double> m = r.mechanisms_deg;
        std::sort(m.begin(), m.end());
        const double step = 180.0 / static_cast<double>(std::max<std::size_t>(r.samples.size(), 1));
        for (std::size_t i = 0; i < m.size();) {
            std::size_t j = i;
            while (j + 1 < m.size() && m[j + 1] - m[j] <= 2.5 * step)
                ++j;
            for (int half = 0; half < 2; ++half) {
                const double a0 = (m[i] - step / 2) * PI / 180 + half * PI;
                const double a1 = (m[j] + step / 2) * PI / 180 + half * PI;
                std::vector<Vec2> arc;
                const int n = std::max(2, static_cast<int>((a1 - a0) / (PI / 90)) + 1);
                for (int k = 0; k <= n; ++k) {
                    const double t = a0 + (a1 - a0) * k / n;
                    arc.push_back({1.04 * R * std::cos(t), 1.04 * R * std::sin(t)});
                }
                svg.polyline(arc, "#d02020", 0.9);
            }
            i = j + 1;
        }
    }
    if (r.converged_count() > 0) {
        for (const auto& [theta, e, colour] : {std::tuple{r.theta_of_e_max(), emax, "#1f5fbf"},
                                               std::tuple{r.theta_of_e_min(), emin, "#d07000"}}) {
            const double t = theta * PI / 180, rad = e_radius(e);
            svg.circle({rad * std::cos(t), rad * std::sin(t)}, 1.0, colour);
        }
    }
    const double panel_w = 2 * R + 24;
    const std::string e_text = "E(\u03b8), N/mm: " + format_number(emin, 3) + " at " +
                               format_fixed(r.theta_of_e_min(), 1) + "\u00b0 to " +
                               format_number(emax, 3) + " at " +
                               format_fixed(r.theta_of_e_max(), 1) + "\u00b0";
    svg.text({0, R + 13}, e_text, fitting_font(e_text, panel_w, 2.8), "#333");
    const std::string e_note =
        std::string(po.log_scale ? "log radius (" + std::to_string(decades) + " decades)"
                                 : "linear radius") +
        ", dots: min orange, max blue" +
        (r.mechanisms_deg.empty()
             ? std::string()
             : "; red: mechanisms (" + std::to_string(r.mechanisms_deg.size()) + " of " +
                   std::to_string(r.samples.size()) + " directions)");
    svg.text({0, R + 9}, e_note, fitting_font(e_note, panel_w, 2.3), "#666");
    // nu panel.
    const double cx = 2 * R + gap;
    for (int k = 1; k <= 4; ++k) {
        ring(cx, R * k / 4, "#dddddd", 0.15, "");
        ring_label(cx, R * k / 4, format_number(nu_floor + nu_span * k / 4, 3));
    }
    axes(cx);
    if (nu_floor < 0)
        ring(cx, R * (-nu_floor) / nu_span, "#999999", 0.2, "stroke-dasharray=\"1,1\"");
    curve(
        cx, [&](const DirectionSample& s) { return R * (s.nu - nu_floor) / nu_span; }, "#c0392b");
    svg.text({cx, R + 13},
             "\u03bd(\u03b8): " + format_fixed(nu_lo, 3) + " to " + format_fixed(nu_hi, 3), 2.8,
             "#333");
    svg.text({cx, R + 9},
             nu_floor < 0 ? "centre " + format_fixed(nu_floor, 3) + ", dashed ring \u03bd = 0"
                          : "centre \u03bd = 0",
             2.3, "#666");
    std::string caption = title + ": " + r.cell.description();
    if (r.tiles > 1)
        caption += ", periodic domain " + std::to_string(r.tiles) + " \u00d7 " +
                   std::to_string(r.tiles) + " cells (--tiles " + std::to_string(r.tiles) + ")";
    caption += ", " + (r.strain == 0 ? std::string("small strain")
                                     : "strain " + format_fixed(100 * r.strain, 1) + " %");
    svg.text({R + gap / 2, -R - 12}, caption,
             fitting_font(caption, view.x_max - view.x_min - 4, 3.0), "#333");
    return svg.str();
}

std::string homogenization_one_line(const HomogenizationResult& r) {
    double emin = r.e_min(), emax = r.e_max();
    std::string s = "E " + format_fixed(emin, 3) + " N/mm at " +
                    format_fixed(r.theta_of_e_min(), 1) + "\u00b0 to " + format_fixed(emax, 3) +
                    " N/mm at " + format_fixed(r.theta_of_e_max(), 1) + "\u00b0";
    if (!r.mechanisms_deg.empty())
        s += ", zero-stiffness mechanism near " + format_fixed(r.mechanisms_deg.front(), 1) +
             "\u00b0 (" + std::to_string(r.mechanisms_deg.size()) + " of " +
             std::to_string(r.samples.size()) + " directions)";
    else
        s += ", anisotropy " + format_fixed(emax / emin, 2);
    return s;
}

std::string homogenization_summary(const HomogenizationResult& r) {
    std::string out;
    out += "unit cell: " + r.cell.description() + " (" + std::to_string(r.free_dofs) +
           " free DoFs, " + r.model + " model: " + r.model_reason + ")\n";
    const int ok = r.converged_count(), n = static_cast<int>(r.samples.size());
    out += "strain: " +
           (r.strain == 0 ? std::string("small (tangent)")
                          : format_number(100 * r.strain, 2) + " % (finite, " +
                                (r.continued_directions() > 0
                                     ? std::to_string(r.rest_directions) +
                                           " directions loaded from rest and " +
                                           std::to_string(r.continued_directions()) +
                                           " continued between them at the full strain"
                                     : std::string("each direction loaded from rest")) +
                                (r.rescued_directions > 0
                                     ? ", " + std::to_string(r.rescued_directions) +
                                           " whose load from rest failed continued from a "
                                           "converged neighbour (the JSON's from_rest_failure)"
                                     : std::string()) +
                                "; cell boundary: " + to_string(r.kinematics) + ")") +
           ", " + std::to_string(n) + " directions in " + format_number(r.seconds, 3) + " s";
    if (r.strain != 0)
        out += ", " + std::to_string(r.iterations) + " Newton iterations";
    if (r.strain != 0 && !r.symmetries.empty()) {
        out += "; " + std::to_string(r.solved_directions) + " solved, the others by the cell's ";
        for (std::size_t i = 0; i < r.symmetries.size(); ++i)
            out += (i == 0 ? "" : i + 1 == r.symmetries.size() ? " and " : ", ") + r.symmetries[i];
    }
    out += "\n";
    if (ok == 0) {
        out += "  no direction converged: no stiffness to report\n";
        if (!r.reason.empty())
            out += "  " + r.reason + "\n";
        return out;
    }
    double nu_min = 1e300, nu_max = -1e300;
    int in_3d = 0, limits = 0;
    for (const auto& smp : r.samples)
        if (smp.converged) {
            nu_min = std::min(nu_min, smp.nu);
            nu_max = std::max(nu_max, smp.nu);
            in_3d += smp.model == "3d" ? 1 : 0;
            limits += smp.limits_engaged ? 1 : 0;
        }
    out += "  E min " + format_number(r.e_min(), 4) + " N/mm at " +
           format_fixed(r.theta_of_e_min(), 1) + " deg, max " + format_number(r.e_max(), 4) +
           " N/mm at " + format_fixed(r.theta_of_e_max(), 1) + " deg";
    if (r.mechanisms_deg.empty() && r.e_min() > 0)
        out += ", anisotropy " + format_number(r.e_max() / r.e_min(), 2) + "\n";
    else
        out += "\n";
    out += "  nu from " + format_number(nu_min, 3) + " to " + format_number(nu_max, 3) + "\n";
    if (!r.mechanisms_deg.empty())
        out += "  zero-stiffness mechanism: E < 0.1 % of the maximum at " +
               std::to_string(r.mechanisms_deg.size()) + " directions, from " +
               format_fixed(r.mechanisms_deg.front(), 1) + " to " +
               format_fixed(r.mechanisms_deg.back(), 1) + " deg\n";
    if (in_3d > 0)
        out += "  " + std::to_string(in_3d) +
               " directions buckle out of plane and were solved in 3D (planar values in the "
               "JSON)\n";
    if (limits > 0)
        out += "  sliding limits carry load in " + std::to_string(limits) + " directions\n";
    if (!r.converged)
        out += "  not converged in " + std::to_string(n - ok) + " of " + std::to_string(n) +
               " directions (left out above): " + r.reason + "\n";
    return out;
}

} // namespace pdw::sim

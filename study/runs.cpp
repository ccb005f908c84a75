#include "runs.hpp"

#include "job/job.hpp"
#include "sim/network.hpp"
#include "study.hpp"

#include <algorithm>
#include <cmath>

namespace pdw::study {

namespace {
using Clock = std::chrono::steady_clock;

double max_e(const Outcome& o) {
    double m = 0;
    for (const auto& [t, e] : o.e)
        m = std::max(m, std::abs(e));
    return m;
}

// E at theta (deg) by linear interpolation between the samples, periodic over 180 deg.
double interpolate(const std::vector<std::pair<double, double>>& s, double theta) {
    if (s.empty())
        return 0;
    if (s.size() == 1)
        return s[0].second;
    theta -= 180 * std::floor(theta / 180);
    auto hi = std::lower_bound(s.begin(), s.end(), std::pair{theta, -1e300});
    const auto& b = hi == s.end() ? s.front() : *hi;
    const auto& a = hi == s.begin() ? s.back() : *(hi - 1);
    double ta = a.first, tb = b.first;
    if (hi == s.begin())
        ta -= 180;
    if (hi == s.end())
        tb += 180;
    if (tb - ta < 1e-12)
        return a.second;
    double w = (theta - ta) / (tb - ta);
    return a.second + w * (b.second - a.second);
}
} // namespace

Outcome run_preview(const design::Design& d, const sim::HomogenizationOptions& o) {
    Outcome out;
    sim::HomogenizationResult r = job::preview(d, o);
    out.converged = r.converged;
    out.reason = r.reason;
    for (const auto& s : r.samples)
        if (s.converged)
            out.e.emplace_back(s.theta_deg, s.e_n_per_mm);
    std::sort(out.e.begin(), out.e.end());
    out.value = out.e.empty() ? 0 : (o.thetas_deg.size() == 1 ? out.e[0].second : max_e(out));
    out.dofs = static_cast<long>(r.free_dofs);
    out.iterations = r.iterations;
    out.model = r.model;
    out.joints = static_cast<long>(r.joints);
    out.sliding = static_cast<long>(r.slides);
    int in_3d = 0, cells = 0;
    for (const auto& s : r.samples)
        if (s.model == "3d") {
            ++in_3d;
            cells = std::max(cells, s.mode_cells);
        }
    if (in_3d > 0 && o.strain != 0)
        out.model = "3d in " + std::to_string(in_3d) + " of " + std::to_string(r.samples.size()) +
                    " directions (" + std::to_string(cells) + " x " + std::to_string(cells) +
                    " cells)";
    return out;
}

Outcome run_simulate(const design::Design& d, design::SimulationSpec spec,
                     const sim::SimulationOptions& o, double load) {
    for (auto& dsp : spec.displace)
        dsp.by_mm = load * dsp.by_mm;
    for (auto& f : spec.forces)
        f.force_n = load * f.force_n;
    for (auto& f : spec.axial_forces)
        f.force_n *= load;
    Outcome out;
    const design::StrandGraph graph = job::strand_graph(d);
    sim::SimulationResult r = job::simulate(d, graph, spec, o);
    out.converged = r.converged;
    out.reason = r.reason;
    out.dofs = static_cast<long>(r.free_dofs);
    out.iterations = r.iterations;
    out.model = r.model;
    out.value = r.max_displacement_mm;
    out.joints = static_cast<long>(r.joints);
    out.sliding = static_cast<long>(r.slides);
    if (r.network) {
        const auto& net = *r.network;
        out.u.assign(graph.crossings.size(), Vec3{});
        for (std::size_t i = 0; i < net.nodes().size(); ++i) {
            const sim::Node& n = net.nodes()[i];
            if (n.crossing < 0)
                continue;
            const auto& q = net.state();
            out.u[static_cast<std::size_t>(n.crossing)] = {
                q[3 * i] - n.rest.x, q[3 * i + 1] - n.rest.y, q[3 * i + 2] - n.rest.z};
        }
    }
    return out;
}

bool StudyOptions::selected(const std::string& id) const {
    return only.empty() || std::find(only.begin(), only.end(), id) != only.end();
}

void StudyOptions::say(const std::string& line) const {
    if (log)
        log(line);
}

double timed(const std::function<Outcome()>& f, Outcome& out) {
    const auto t0 = Clock::now();
    out = f();
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

double error_same_directions(const Outcome& a, const Outcome& ref) {
    const double scale = max_e(ref);
    double err = 0;
    for (const auto& [theta, e] : a.e)
        err = std::max(err, std::abs(e - interpolate(ref.e, theta)));
    return scale > 0 ? err / scale : 0;
}

double error_interpolated(const Outcome& a, const Outcome& ref) {
    const double scale = max_e(ref);
    double err = 0;
    for (const auto& [theta, e] : ref.e)
        err = std::max(err, std::abs(interpolate(a.e, theta) - e));
    return scale > 0 ? err / scale : 0;
}

double error_displacement(const Outcome& a, const Outcome& ref) {
    // Over the crossings, and the largest displacement anywhere (a scene without crossings, or
    // whose crossings barely move: the column, the turned joint).
    double scale = ref.value;
    for (const auto& u : ref.u)
        scale = std::max(scale, std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z));
    if (a.u.size() != ref.u.size() || !(scale > 0))
        return 1;
    double best = 1e300;
    for (double mirror : {1.0, -1.0}) {
        double err = 0;
        for (std::size_t i = 0; i < a.u.size(); ++i) {
            const double dx = a.u[i].x - ref.u[i].x, dy = a.u[i].y - ref.u[i].y,
                         dz = mirror * a.u[i].z - ref.u[i].z;
            err = std::max(err, std::sqrt(dx * dx + dy * dy + dz * dz));
        }
        best = std::min(best, err);
    }
    return std::max(best, std::abs(a.value - ref.value)) / scale;
}

std::string grid_json(double pitch_mm, const std::string& connection) {
    return R"({"pdwcam": 1, "name": "grid-)" + connection + "-" + std::to_string(pitch_mm) +
           R"(", "patterns": [{"type": "grid", "id": "g", "rows": 8, "columns": 8, "pitch_mm": )" +
           std::to_string(pitch_mm) + R"(, "connections": {"default": ")" + connection + R"("}}]})";
}

} // namespace pdw::study

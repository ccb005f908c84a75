// The study's outputs: CSV of every point, an SVG chart per case, docs/speed-accuracy.md.
#include "core/error.hpp"
#include "core/svg.hpp"
#include "core/text.hpp"
#include "study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

namespace pdw::study {

namespace {

std::string g(double v, int digits = 3) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}
std::string seconds(double t) {
    if (t < 1e-3)
        return g(1e6 * t, 3) + " us";
    if (t < 1)
        return g(1e3 * t, 3) + " ms";
    return g(t, 3) + " s";
}
std::string percent(double e) {
    if (e < 0)
        return "-";
    if (e < 1e-6)
        return "< 1e-4 %";
    return g(100 * e, 2) + " %";
}

std::string verdict(double margin) {
    if (margin <= 1 + 1e-12)
        return "on it";
    if (margin <= 1.1)
        return "within 10 % (x" + g(margin, 3) + ")";
    return "**no** (x" + g(margin, 3) + " behind)";
}

std::string verdict_short(double margin) {
    return margin <= 1 + 1e-12 ? std::string("on the front")
                               : "x" + g(margin, 3) + " behind the front";
}

const char* const PALETTE[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd",
                               "#8c564b", "#e377c2", "#17becf", "#7f7f7f"};

} // namespace

std::string points_csv(const std::vector<CaseResult>& cases) {
    std::ostringstream o;
    o << "case,knob,setting,default,converged,time_s,error,error_analytic,value,dofs,iterations,"
         "model,on_front,note\n";
    for (const auto& c : cases) {
        const auto front = pareto_front(c.points);
        for (std::size_t i = 0; i < c.points.size(); ++i) {
            const Point& p = c.points[i];
            const bool on = std::find(front.begin(), front.end(), i) != front.end();
            o << csv_field(c.id) << ',' << csv_field(p.knob) << ',' << csv_field(p.setting) << ','
              << (p.is_default ? 1 : 0) << ',' << (p.converged ? 1 : 0) << ',' << g(p.time_s, 6)
              << ',' << g(p.error, 6) << ',' << (p.error_analytic < 0 ? "" : g(p.error_analytic, 6))
              << ',' << g(p.value, 8) << ',' << p.dofs << ',' << p.iterations << ','
              << csv_field(p.model) << ',' << (on ? 1 : 0) << ',' << csv_field(p.note) << '\n';
        }
        o << csv_field(c.id) << ",reference," << csv_field(c.reference) << ",0,1,"
          << g(c.reference_time_s, 6) << ",0,"
          << (c.analytic_value > 0
                  ? g(std::abs(c.reference_value - c.analytic_value) / c.analytic_value, 6)
                  : "")
          << ',' << g(c.reference_value, 8) << ",,,,0,\n";
    }
    return o.str();
}

std::string chart_svg(const CaseResult& c) {
    const double W = 760, H = 500, left = 72, right = 230, top = 62, bottom = 56;
    const double pw = W - left - right, ph = H - top - bottom;
    constexpr double FLOOR = 1e-9;
    double tmin = 1e300, tmax = 0, emin = 1e300, emax = 0;
    for (const auto& p : c.points) {
        tmin = std::min(tmin, p.time_s);
        tmax = std::max(tmax, p.time_s);
        if (p.converged) {
            emin = std::min(emin, std::max(FLOOR, p.error));
            emax = std::max(emax, std::max(FLOOR, p.error));
        }
    }
    if (c.points.empty() || !(tmax > 0)) {
        tmin = 1e-3;
        tmax = 1;
    }
    if (!(emax > 0)) {
        emin = 1e-6;
        emax = 1;
    }
    const double x0 = std::floor(std::log10(std::max(1e-7, tmin))),
                 x1 = std::max(x0 + 1, std::ceil(std::log10(tmax)));
    const double y0 = std::floor(std::log10(emin)),
                 y1 = std::max(y0 + 1, std::ceil(std::log10(emax)) + 0.0);
    auto X = [&](double t) {
        return left + pw * (std::log10(std::max(t, 1e-12)) - x0) / (x1 - x0);
    };
    auto Y = [&](double e) {
        return top + ph * (1 - (std::log10(std::max(FLOOR, e)) - y0) / (y1 - y0));
    };
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" viewBox=\"0 0 " << W << ' ' << H << "\" font-family=\"sans-serif\">\n";
    o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    o << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\" font-weight=\"bold\">"
      << xml_escape(c.title) << "</text>\n";
    o << "<text x=\"" << left
      << "\" y=\"40\" font-size=\"10.5\" fill=\"#444\">error: " << xml_escape(c.metric)
      << "</text>\n";
    o << "<text x=\"" << left
      << "\" y=\"54\" font-size=\"10.5\" fill=\"#444\">reference: " << xml_escape(c.reference)
      << " (" << xml_escape(seconds(c.reference_time_s)) << ")</text>\n";
    // Axes and decade grid.
    o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"#333\"/>\n";
    for (double k = x0; k <= x1 + 1e-9; k += 1) {
        const double x = X(std::pow(10.0, k));
        o << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << top + ph
          << "\" stroke=\"#ddd\"/>\n<text x=\"" << x << "\" y=\"" << top + ph + 16
          << "\" font-size=\"11\" text-anchor=\"middle\">" << xml_escape(seconds(std::pow(10.0, k)))
          << "</text>\n";
    }
    for (double k = y0; k <= y1 + 1e-9; k += 1) {
        const double y = Y(std::pow(10.0, k));
        o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + pw << "\" y2=\"" << y
          << "\" stroke=\"#ddd\"/>\n<text x=\"" << left - 6 << "\" y=\"" << y + 4
          << "\" font-size=\"11\" text-anchor=\"end\">1e" << static_cast<int>(k) << "</text>\n";
    }
    o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 14
      << "\" font-size=\"12\" text-anchor=\"middle\">wall time (median of 3 runs; log)</text>\n";
    o << "<text transform=\"translate(18," << top + ph / 2
      << ") rotate(-90)\" font-size=\"12\" text-anchor=\"middle\">relative error (log)</text>\n";
    // The Pareto front as a staircase.
    auto front = pareto_front(c.points);
    std::sort(front.begin(), front.end(), [&](std::size_t a, std::size_t b) {
        return c.points[a].time_s < c.points[b].time_s;
    });
    if (!front.empty()) {
        o << "<polyline fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.5\" "
             "stroke-dasharray=\"5 3\" points=\"";
        for (std::size_t k = 0; k < front.size(); ++k) {
            const Point& p = c.points[front[k]];
            if (k > 0)
                o << X(p.time_s) << ',' << Y(c.points[front[k - 1]].error) << ' ';
            o << X(p.time_s) << ',' << Y(p.error) << ' ';
        }
        o << "\"/>\n";
    }
    // Points by knob.
    std::map<std::string, std::string> colour;
    std::vector<std::string> knobs;
    for (const auto& p : c.points)
        if (!colour.count(p.knob)) {
            colour[p.knob] = PALETTE[knobs.size() % std::size(PALETTE)];
            knobs.push_back(p.knob);
        }
    std::vector<std::tuple<double, double, double>> labels; // x, y, width of placed labels
    for (const auto& p : c.points) {
        const double x = X(p.time_s);
        if (!p.converged) {
            const double y = top + 8;
            o << "<path d=\"M" << x - 4 << ',' << y - 4
              << " l8,8 m0,-8 l-8,8\" stroke=\"#d62728\" "
                 "stroke-width=\"2\"/>\n<text x=\""
              << x + 6 << "\" y=\"" << y + 4 << "\" font-size=\"9\" fill=\"#d62728\">"
              << xml_escape(p.setting) << ": failed</text>\n";
            continue;
        }
        const double y = Y(p.error);
        o << "<g><title>"
          << xml_escape(p.knob + ": " + p.setting + ", " + seconds(p.time_s) + ", error " +
                        percent(p.error))
          << "</title><circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"4\" fill=\""
          << colour[p.knob] << "\"/></g>\n";
        // A label where it does not overwrite another (points at the same error crowd: the
        // tables and the tooltips name them all).
        const double w = 5.0 * static_cast<double>(p.setting.size());
        double ly = y - 5;
        bool free = false;
        for (int attempt = 0; attempt < 4 && !free; ++attempt) {
            free = true;
            for (const auto& [lx0, ly0, lw] : labels)
                if (std::abs(ly0 - ly) < 10 && x + 6 < lx0 + lw && lx0 < x + 6 + w)
                    free = false;
            if (!free)
                ly += 11;
        }
        if (free) {
            labels.emplace_back(x + 6, ly, w);
            o << "<text x=\"" << x + 6 << "\" y=\"" << ly << "\" font-size=\"9\" fill=\"#333\">"
              << xml_escape(p.setting) << "</text>\n";
        }
        if (p.is_default)
            o << "<circle cx=\"" << x << "\" cy=\"" << y
              << "\" r=\"10\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/>\n";
    }
    // Legend.
    double ly = top + 8;
    const double lx = left + pw + 16;
    for (const auto& k : knobs) {
        o << "<circle cx=\"" << lx << "\" cy=\"" << ly << "\" r=\"4\" fill=\"" << colour[k]
          << "\"/><text x=\"" << lx + 10 << "\" y=\"" << ly + 4 << "\" font-size=\"11\">"
          << xml_escape(k) << "</text>\n";
        ly += 18;
    }
    o << "<circle cx=\"" << lx << "\" cy=\"" << ly
      << "\" r=\"8\" fill=\"none\" stroke=\"black\" "
         "stroke-width=\"2\"/><text x=\""
      << lx + 14 << "\" y=\"" << ly + 4 << "\" font-size=\"11\">pdwcam's default</text>\n";
    ly += 20;
    o << "<line x1=\"" << lx - 8 << "\" y1=\"" << ly << "\" x2=\"" << lx + 8 << "\" y2=\"" << ly
      << "\" stroke=\"#d62728\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/><text x=\""
      << lx + 14 << "\" y=\"" << ly + 4 << "\" font-size=\"11\">Pareto front</text>\n";
    ly += 20;
    o << "<path d=\"M" << lx - 4 << ',' << ly - 4
      << " l8,8 m0,-8 l-8,8\" stroke=\"#d62728\" "
         "stroke-width=\"2\"/><text x=\""
      << lx + 14 << "\" y=\"" << ly + 4 << "\" font-size=\"11\">did not converge</text>\n";
    ly += 26;
    o << "<text x=\"" << lx - 8 << "\" y=\"" << ly
      << "\" font-size=\"11\">default: " << xml_escape(verdict_short(c.default_margin))
      << "</text>\n";
    o << "<text x=\"" << lx - 8 << "\" y=\"" << ly + 15
      << "\" font-size=\"11\">among checked settings:</text>\n<text x=\"" << lx - 8 << "\" y=\""
      << ly + 30 << "\" font-size=\"11\">" << xml_escape(verdict_short(c.default_margin_checked))
      << "</text>\n";
    o << "</svg>\n";
    return o.str();
}

std::string failure_csv(const std::vector<FailureRow>& rows) {
    std::ostringstream o;
    o << "case,rung,converged,iterations,time_s,difference,cause\n";
    const auto names = ladder_names();
    for (const auto& r : rows) {
        for (std::size_t k = 0; k < r.rungs.size(); ++k)
            o << csv_field(r.id) << ',' << csv_field(names[k]) << ','
              << (r.rungs[k].converged ? 1 : 0) << ',' << r.rungs[k].iterations << ','
              << g(r.rungs[k].time_s, 6) << ','
              << (r.rungs[k].difference < 0 ? "" : g(r.rungs[k].difference, 6)) << ','
              << csv_field(r.rungs[k].cause) << '\n';
        if (!r.note.empty())
            o << csv_field(r.id) << ",geometry,,,,," << csv_field(r.note) << '\n';
    }
    return o.str();
}

std::string model_csv(const std::vector<ModelRow>& rows) {
    std::ostringstream o;
    o << "case,chosen,dofs,sliding,joints,time_s,full_time_s,difference_same_resolution,"
         "difference_fine,note\n";
    for (const auto& r : rows)
        o << csv_field(r.id) << ',' << csv_field(r.chosen) << ',' << r.dofs << ',' << r.sliding
          << ',' << r.joints << ',' << g(r.time_s, 6) << ',' << g(r.full_time_s, 6) << ','
          << g(r.difference_same, 6) << ',' << (r.difference < 0 ? "" : g(r.difference, 6)) << ','
          << csv_field(r.note) << '\n';
    return o.str();
}

std::string failure_table(const std::vector<FailureRow>& failures) {
    std::ostringstream o;
    o << "Each hard case under plain Newton (full steps, no "
         "regularisation, no line search) and each strategy added in turn; all but the last rung "
         "take the whole load in one step. Cells: converged (and whether to pdwcam's state: the "
         "largest difference of E or of the crossings' displacements, relative, \"same\" up to "
         "0.1 %) or the cause, Newton iterations, time.\n\n| case |";
    const auto names = ladder_names();
    for (const auto& n : names)
        o << ' ' << n << " |";
    o << "\n|---|";
    for (std::size_t k = 0; k < names.size(); ++k)
        o << "---|";
    o << "\n";
    for (const auto& r : failures) {
        o << "| " << r.title << " |";
        if (r.rungs.empty()) {
            o << ' ' << r.note << " |";
            for (std::size_t k = 1; k < names.size(); ++k)
                o << " |";
        }
        for (const auto& l : r.rungs) {
            o << ' ' << (l.converged ? "converged" : l.cause);
            if (l.converged && l.difference >= 0)
                o << (l.difference <= 1e-3 ? " (same state" : " (**another state**") << ", "
                  << percent(l.difference) << " off)";
            o << ", " << l.iterations << " it, " << seconds(l.time_s) << " |";
        }
        o << "\n";
    }
    return o.str();
}

std::string report_markdown(const std::vector<CaseResult>& cases,
                            const std::vector<FailureRow>& failures,
                            const std::vector<ModelRow>& models, const std::string& svg_dir,
                            double total_seconds) {
    std::ostringstream o;
    o << "# Speed against accuracy\n\n"
         "Generated by `bench/speed_accuracy.sh` (`pdwcam-study`) in "
      << g(total_seconds, 3)
      << " s; do not edit by hand. Every point is a whole `preview` or `simulate` computation "
         "(`job::preview`, `job::simulate`, as the CLI runs them) timed in one process, the median "
         "of 3 runs (more for runs of milliseconds, one where the first takes over 5 s; at most "
         "30 s per point; the settings of a case timed in turn, round by round, so load on the "
         "shared machine falls on all of them alike), against a converged reference of the same "
         "case (finer resolution, "
         "tighter tolerance). The CSV of every point is [points.csv]("
      << svg_dir
      << "/points.csv). The default is *within 10 % of the front* when no setting is more "
         "than 1.1x faster at no worse error, nor more than 1.1x more accurate in no more "
         "time (errors below 1e-9 count as equal). *Among checked settings* leaves out the "
         "`planar` model at finite strain, which skips the out-of-plane stability check the "
         "default `auto` makes: it is fast, and right only where that check would have passed "
         "(the buckling pull shows what it gives where it does not). What the figures mean "
         "for the defaults is in [simulation.md](simulation.md#speed-against-accuracy).\n\n";
    o << "## The chart\n\n";
    o << "| case | default: time | error | vs analytic | on the front? | among checked settings "
         "| fastest within the default's error |\n|---|---|---|---|---|---|---|\n";
    for (const auto& c : cases) {
        const Point* def = nullptr;
        for (const auto& p : c.points)
            if (p.is_default && (!def || p.knob == "defaults"))
                def = &p;
        std::string best = "-";
        if (def) {
            double bt = def->time_s;
            for (const auto& p : c.points)
                if (p.converged && p.error <= std::max(def->error, 1e-9) * 1.1 && p.time_s < bt) {
                    bt = p.time_s;
                    best = p.knob + ": " + p.setting + " (" + seconds(p.time_s) + ", " +
                           percent(p.error) + ")";
                }
        }
        o << "| [" << c.title << "](" << svg_dir << "/" << c.id << ".svg) | "
          << (def ? seconds(def->time_s) : "-") << " | " << (def ? percent(def->error) : "-")
          << " | " << (def ? percent(def->error_analytic) : "-") << " | "
          << verdict(c.default_margin) << " | " << verdict(c.default_margin_checked) << " | "
          << best << " |\n";
    }
    o << "\n";
    for (const auto& c : cases) {
        o << "### " << c.title << "\n\n![" << c.id << "](" << svg_dir << "/" << c.id
          << ".svg)\n\nReference: " << c.reference << ", " << seconds(c.reference_time_s)
          << ", value " << g(c.reference_value, 6);
        if (c.analytic_value > 0)
            o << " (analytic " << g(c.analytic_value, 6) << ", "
              << percent(std::abs(c.reference_value - c.analytic_value) / c.analytic_value)
              << " off)";
        o << ".\n\n| knob | setting | time | error | vs analytic | DoFs | iterations | model | "
             "note |\n|---|---|---|---|---|---|---|---|---|\n";
        for (const auto& p : c.points)
            o << "| " << p.knob << " | " << p.setting << (p.is_default ? " **(default)**" : "")
              << " | " << seconds(p.time_s) << " | " << (p.converged ? percent(p.error) : "failed")
              << " | " << percent(p.error_analytic) << " | " << p.dofs << " | " << p.iterations
              << " | " << p.model << " | " << single_line(p.note) << " |\n";
        o << "\n";
    }
    o << "## Where methods fail\n\n" << failure_table(failures);
    o << "\n## Model no more than the scene needs\n\nWhat pdwcam chose (`auto`) against the full "
         "3D model at the same resolution (what the model choice costs) and, for the simulate "
         "scenes, at half the edge length (model and discretisation together). The difference "
         "is the largest crossing displacement difference over the largest displacement "
         "(simulate) or the largest E difference over the largest E (preview at 10 % strain, at "
         "0, 45 and 90 deg; the squares at 45 deg, ~40 s per direction in 3D). More than 1 % at "
         "the same resolution where auto chose less "
         "would be a bug.\n\n| scene | chosen | DoFs | sliding | joints | time | full 3D | "
         "vs 3D, same resolution | vs 3D, fine | note "
         "|\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : models)
        o << "| " << r.title << " | " << r.chosen << " | " << r.dofs << " | " << r.sliding << " | "
          << r.joints << " | " << seconds(r.time_s) << " | " << seconds(r.full_time_s) << " | "
          << percent(r.difference_same) << " | " << percent(r.difference) << " | "
          << single_line(r.note) << " |\n";
    return o.str();
}

std::string replace_marked(const std::string& doc, const std::string& file, const std::string& name,
                           const std::string& body) {
    const std::string begin = "<!-- " + name + ":begin -->\n", end = "<!-- " + name + ":end -->";
    const auto b = doc.find(begin);
    const auto e = b == std::string::npos ? b : doc.find(end, b);
    if (e == std::string::npos)
        throw InputError(file, "",
                         "the document has no lines \"" + begin.substr(0, begin.size() - 1) +
                             "\" ... \"" + end + "\" to replace");
    return doc.substr(0, b + begin.size()) + body + doc.substr(e);
}

} // namespace pdw::study

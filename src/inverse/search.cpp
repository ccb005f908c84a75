// The search of `pdwcam inverse`: screening by the small-strain tangent (exhaustive over the
// symmetry classes, or an evolutionary search with a fixed seed), shard merging, and the
// verification of the best by the fabrication planner and at finite strain.
#include "core/error.hpp"
#include "design/patterns.hpp"
#include "design/strand_graph.hpp"
#include "gcode/toolpath.hpp"
#include "inverse/inverse.hpp"
#include "job/job.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <thread>

namespace pdw::inverse {

namespace {

constexpr double MECHANISM_RATIO = 1e-3; // as sim::homogenize's mechanisms_deg
constexpr double EXHAUSTIVE_LIMIT = 2e6; // assignments enumerated at most
constexpr std::size_t POPULATION = 32;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int thread_count(const Options& o) {
    if (o.threads > 0)
        return o.threads;
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Runs fn(i) for i in [0, n) on up to `threads` threads; the first exception is rethrown.
template <class F> void parallel_for(std::size_t n, int threads, F fn) {
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::atomic<bool> failed{false};
    auto work = [&] {
        for (std::size_t i; !failed && (i = next++) < n;) {
            try {
                fn(i);
            } catch (...) {
                if (!failed.exchange(true))
                    error = std::current_exception();
            }
        }
    };
    const auto t = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, threads)));
    std::vector<std::thread> pool;
    for (std::size_t k = 1; k < t; ++k)
        pool.emplace_back(work);
    work();
    for (auto& th : pool)
        th.join();
    if (error)
        std::rethrow_exception(error);
}

// A goal on a positive quantity, on a log scale: 1 at the edge of the tolerance.
double log_residual(double x, const Term& t) {
    x = std::max(x, 1e-300);
    const double scale = std::log1p(t.tolerance);
    if (t.value)
        return std::abs(std::log(x / *t.value)) / scale;
    double r = 0;
    if (t.min)
        r = std::max(r, std::log(*t.min / x));
    if (t.max)
        r = std::max(r, std::log(x / *t.max));
    return r / scale;
}

double abs_residual(double x, const Term& t) {
    if (t.value)
        return std::abs(x - *t.value) / t.tolerance;
    double r = 0;
    if (t.min)
        r = std::max(r, *t.min - x);
    if (t.max)
        r = std::max(r, x - *t.max);
    return r / t.tolerance;
}

// The profile's residuals seen in the orientation `point` of its class.
std::vector<double> residuals(const Target& target, const Space& sp, const Profile& p, int point) {
    std::vector<double> r;
    const double floor_e = 1e-12 * std::max(p.e_max, 1e-300);
    for (const Term& t : target.terms) {
        if (!p.ok) {
            r.push_back(1e6);
            continue;
        }
        auto sample = [&] {
            return sim::tangent_sample(p.tangent, p.area_mm2, sp.source_theta(point, t.theta_deg));
        };
        switch (t.kind) {
        case Term::Kind::Modulus:
            r.push_back(log_residual(std::max(sample().e_n_per_mm, floor_e), t));
            break;
        case Term::Kind::Poisson:
            r.push_back(abs_residual(sample().nu, t));
            break;
        case Term::Kind::Anisotropy:
            r.push_back(log_residual(p.e_max / std::max(p.e_min, floor_e), t));
            break;
        case Term::Kind::Mechanism: {
            double m = std::max(sample().e_n_per_mm, floor_e) / p.e_max;
            bool is = m < MECHANISM_RATIO;
            // 0 when as wanted, else past 1 by the decades to the threshold.
            r.push_back(is == t.mechanism ? 0 : 1 + std::abs(std::log10(m / MECHANISM_RATIO)));
            break;
        }
        case Term::Kind::FiniteModulus:
            r.push_back(std::numeric_limits<double>::quiet_NaN());
            break;
        }
    }
    return r;
}

// Met candidates first, by the secondary objective; then by distance.
bool better(const Target& target, const Candidate& a, const Candidate& b) {
    if (a.refused.empty() != b.refused.empty())
        return a.refused.empty(); // the planner's refusals are never proposed
    if (a.met != b.met)
        return a.met;
    auto secondary = [&](const Candidate& c) {
        if (target.secondary == Secondary::PrintTime && c.verified)
            return c.print_time_s;
        return c.sliding_fraction;
    };
    double da = a.distance, db = b.distance;
    double sa = secondary(a), sb = secondary(b);
    auto close = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(x, y); };
    if (a.met) {
        if (!close(sa, sb))
            return sa < sb;
        if (!close(da, db))
            return da < db;
    } else {
        if (!close(da, db))
            return da < db;
        if (!close(sa, sb))
            return sa < sb;
    }
    if (a.param != b.param)
        return a.param < b.param;
    return a.order < b.order;
}

} // namespace

std::vector<std::string> combination_labels(const Target& t, std::size_t param) {
    const std::vector<std::size_t> pick = batch::combination(t.parameters, param);
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < t.parameters.size(); ++i)
        labels.push_back(t.parameters[i].labels[pick[i]]);
    return labels;
}

namespace {

struct Combo {
    std::vector<std::size_t> pick;
    std::vector<std::string> labels;
};

std::vector<Combo> combos_of(const Target& t) {
    std::size_t total = 1;
    for (const auto& p : t.parameters)
        total *= p.values_json.size();
    std::vector<Combo> out;
    for (std::size_t k = 0; k < total; ++k)
        out.push_back({batch::combination(t.parameters, k), combination_labels(t, k)});
    return out;
}

// The spaces and base designs of every parameter combination.
struct Setup {
    std::vector<Combo> combos;
    std::vector<design::Design> bases;
};

Setup set_up(const Target& t, Result& r) {
    Setup s;
    s.combos = combos_of(t);
    for (const Combo& c : s.combos) {
        std::string error;
        std::string text = batch::apply_values(t.base_json, t.parameters, c.pick, t.file, &error);
        if (!error.empty())
            throw InputError(t.file, "/parameters", error);
        design::Design d = design::parse_design(text, t.base_file);
        if (!d.overrides.empty())
            throw InputError(t.file, "/base",
                             "the base design has per-crossing overrides; they would break the "
                             "periodic cell the search assigns");
        if (d.patterns.size() == 1 && design::is_single_strand(d.patterns[0]))
            throw InputError(t.file, "/base",
                             "the base design's pattern is a curve; inverse "
                             "design needs a grid, squares or circles pattern");
        r.spaces.push_back(build_space(d, t.columns, t.rows, t.codes, t.file, "/cell"));
        if (r.spaces.back().group.empty())
            throw std::logic_error("inverse: a symmetry group without the identity");
        r.designs.push_back(text);
        s.bases.push_back(std::move(d));
    }
    return s;
}

double sliding_fraction(const Assignment& x) {
    if (x.empty())
        return 0;
    std::size_t n = 0;
    for (auto s : x)
        n += s != Fused ? 1 : 0;
    return static_cast<double>(n) / static_cast<double>(x.size());
}

// Why the fabrication planner refuses the design's toolpath ("" when it plans it).
std::string planner_refusal(const design::Design& d) {
    try {
        const design::StrandGraph g = job::strand_graph(d);
        gcode::plan_toolpath(d, g, d.presets);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// Homogenises a class representative and picks its best printable orientation for the target.
Candidate candidate_of(const Target& t, const Space& sp, const design::Design& base,
                       const Assignment& rep, std::size_t param, std::size_t order,
                       const std::vector<std::string>& labels) {
    Candidate c;
    c.param = param;
    c.order = order;
    c.labels = labels;
    c.profile = homogenise(with_assignment(base, sp, rep));
    c.class_size = sp.class_size(rep);
    c.sliding_fraction = sliding_fraction(rep);
    // The orientations of the class (each point operation's first group element), best
    // first; the lowest image breaks ties, so the result does not depend on the group's order.
    std::vector<Candidate> orientations;
    std::set<int> points;
    for (const Symmetry& g : sp.group) {
        if (!points.insert(g.point).second)
            continue;
        Candidate o = c;
        o.point = g.point;
        o.member = sp.apply(g, rep);
        o.residuals = residuals(t, sp, c.profile, g.point);
        finish_distance(t, o);
        orientations.push_back(std::move(o));
    }
    std::sort(orientations.begin(), orientations.end(), [](const Candidate& a, const Candidate& b) {
        if (std::abs(a.distance - b.distance) > 1e-12 * std::max(a.distance, b.distance))
            return a.distance < b.distance;
        return a.member < b.member;
    });
    // The planner decides what is printable: the first orientation whose specimen it plans.
    for (Candidate& o : orientations) {
        o.refused = planner_refusal(with_assignment(base, sp, o.member));
        if (o.refused.empty())
            return std::move(o);
    }
    return std::move(orientations.front());
}

// Evolutionary search over one parameter combination: (mu + lambda) with tournament selection,
// uniform crossover and mutation of 1-3 sites; every child is a class representative never
// evaluated before. Deterministic for a seed (evaluation order does not matter).
std::vector<Candidate> evolve(const Target& t, const Space& sp, const design::Design& base,
                              std::size_t param, const std::vector<std::string>& labels,
                              long budget, int threads, const Options& o) {
    std::mt19937_64 rng(t.seed * 1000003ULL + param);
    const std::size_t n = sp.sites.size();
    std::set<Assignment> seen; // class representatives evaluated
    std::vector<Candidate> all;
    auto random_assignment = [&] {
        Assignment x(n);
        for (std::size_t k = 0; k < n; ++k)
            x[k] = sp.allowed[k][rng() % sp.allowed[k].size()];
        return x;
    };
    auto evaluate_batch = [&](std::vector<Assignment> reps) {
        std::vector<Candidate> out(reps.size());
        std::size_t base_order = all.size();
        parallel_for(reps.size(), threads, [&](std::size_t i) {
            out[i] = candidate_of(t, sp, base, reps[i], param, base_order + i, labels);
        });
        for (auto& c : out) {
            seen.insert(sp.canonical(c.member));
            all.push_back(std::move(c));
        }
    };
    auto fresh = [&](Assignment x, std::set<Assignment>& batch) {
        Assignment rep = sp.canonical(x);
        if (seen.count(rep) || batch.count(rep))
            return false;
        batch.insert(rep);
        return true;
    };
    // The first generation: the uniform assignments, then random ones.
    std::set<Assignment> first;
    for (std::size_t s = 0; s < 3; ++s) {
        Assignment x(n);
        bool ok = true;
        for (std::size_t k = 0; k < n && ok; ++k) {
            ok = std::binary_search(sp.allowed[k].begin(), sp.allowed[k].end(),
                                    static_cast<std::uint8_t>(s));
            x[k] = static_cast<std::uint8_t>(s);
        }
        if (ok)
            fresh(x, first);
    }
    for (int tries = 0; first.size() < POPULATION && tries < 1000; ++tries)
        fresh(random_assignment(), first);
    evaluate_batch({first.begin(), first.end()});
    std::vector<std::size_t> population(all.size());
    for (std::size_t i = 0; i < all.size(); ++i)
        population[i] = i;
    auto by_rank = [&](std::size_t a, std::size_t b) { return better(t, all[a], all[b]); };
    std::sort(population.begin(), population.end(), by_rank);
    int stale = 0;
    for (int gen = 1; static_cast<long>(all.size()) < budget; ++gen) {
        auto pick = [&] {
            std::size_t a = rng() % population.size(), b = rng() % population.size();
            return all[population[std::min(a, b)]].member; // population is sorted
        };
        std::set<Assignment> batch;
        const std::size_t want =
            std::min<std::size_t>(POPULATION, static_cast<std::size_t>(budget) - all.size());
        for (int tries = 0; batch.size() < want && tries < 50 * static_cast<int>(want); ++tries) {
            Assignment x = pick();
            if (rng() % 2 == 0) {
                Assignment y = pick();
                for (std::size_t k = 0; k < n; ++k)
                    if (rng() % 2)
                        x[k] = y[k];
            }
            int flips = 1 + static_cast<int>(rng() % 3);
            for (int f = 0; f < flips; ++f) {
                std::size_t k = rng() % n;
                const auto& a = sp.allowed[k];
                if (a.size() > 1)
                    x[k] = a[(std::find(a.begin(), a.end(), x[k]) - a.begin() + 1 +
                              static_cast<std::ptrdiff_t>(rng() % (a.size() - 1))) %
                             static_cast<std::ptrdiff_t>(a.size())];
            }
            fresh(x, batch);
        }
        if (batch.empty())
            break; // every class reachable from here has been evaluated
        const Candidate best_before = all[population.front()];
        evaluate_batch({batch.begin(), batch.end()});
        population.clear();
        for (std::size_t i = 0; i < all.size(); ++i)
            population.push_back(i);
        std::sort(population.begin(), population.end(), by_rank);
        population.resize(std::min(population.size(), POPULATION));
        stale = better(t, all[population.front()], best_before) ? 0 : stale + 1;
        std::size_t met = 0;
        for (std::size_t i : population)
            met += all[i].met ? 1 : 0;
        if (o.say && gen % 10 == 0)
            o.say("  generation " + std::to_string(gen) + ": " + std::to_string(all.size()) +
                  " evaluated, best distance " + std::to_string(all[population.front()].distance));
        // Converged to the tolerance: enough candidates meet the target and the best has not
        // moved for 10 generations.
        if (met >= static_cast<std::size_t>(t.verify) && stale >= 10)
            break;
    }
    return all;
}

} // namespace

void finish_distance(const Target& t, Candidate& c) {
    double sum = 0, w = 0;
    bool met = c.profile.ok;
    for (std::size_t i = 0; i < t.terms.size(); ++i) {
        double r = c.residuals[i];
        if (std::isnan(r)) {
            met = false;
            continue;
        }
        sum += t.terms[i].weight * r * r;
        w += t.terms[i].weight;
        met = met && r <= 1;
    }
    c.distance = w > 0 ? std::sqrt(sum / w) : 0;
    c.met = met;
}

void evaluate(const Target& t, const Space& sp, Candidate& c) {
    std::vector<double> r = residuals(t, sp, c.profile, c.point);
    // Verified finite-strain residuals stay.
    for (std::size_t i = 0; i < r.size() && i < c.residuals.size(); ++i)
        if (std::isnan(r[i]))
            r[i] = c.residuals[i];
    c.residuals = std::move(r);
    finish_distance(t, c);
}

double achieved(const Target& t, const Space& sp, const Candidate& c, std::size_t k) {
    const Term& term = t.terms[k];
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!c.profile.ok)
        return nan;
    auto sample = [&] {
        return sim::tangent_sample(c.profile.tangent, c.profile.area_mm2,
                                   sp.source_theta(c.point, term.theta_deg));
    };
    switch (term.kind) {
    case Term::Kind::Modulus:
        return sample().e_n_per_mm;
    case Term::Kind::Poisson:
        return sample().nu;
    case Term::Kind::Anisotropy:
        return c.profile.e_max / std::max(c.profile.e_min, 1e-12 * c.profile.e_max);
    case Term::Kind::Mechanism:
        return sample().e_n_per_mm / c.profile.e_max;
    case Term::Kind::FiniteModulus:
        return k < c.finite.size() && c.finite[k].converged ? c.finite[k].e_n_per_mm : nan;
    }
    return nan;
}

Profile homogenise(const design::Design& d) {
    Profile p;
    sim::HomogenizationOptions ho;
    ho.directions = 4;
    ho.lattice_directions = false;
    ho.model.threads = 1;
    try {
        sim::HomogenizationResult r = job::preview(d, ho);
        if (!r.converged || !r.has_tangent) {
            p.reason = r.reason.empty() ? "no tangent" : r.reason;
            return p;
        }
        p.tangent = r.tangent;
        p.area_mm2 = r.cell_area_mm2;
    } catch (const Error& e) {
        p.reason = e.what();
        return p;
    }
    p.e_min = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 180; ++k) {
        double e = sim::tangent_sample(p.tangent, p.area_mm2, k).e_n_per_mm;
        p.e_min = std::min(p.e_min, e);
        p.e_max = std::max(p.e_max, e);
    }
    p.ok = std::isfinite(p.e_min) && p.e_max > 0;
    if (!p.ok)
        p.reason = "the cell has no stiffness in any direction";
    return p;
}

void rank(const Target& t, std::vector<Candidate>& v) {
    std::sort(v.begin(), v.end(),
              [&](const Candidate& a, const Candidate& b) { return better(t, a, b); });
}

Result prepare(const Target& t) {
    Result r;
    set_up(t, r);
    r.summary.group_order = r.spaces.front().group.size();
    for (const Space& sp : r.spaces)
        r.summary.assignments += sp.assignments();
    return r;
}

Result screen(const Target& t, const Options& o) {
    auto t0 = std::chrono::steady_clock::now();
    Result r;
    Setup s = set_up(t, r);
    const int threads = thread_count(o);
    r.summary.threads = threads;
    r.summary.group_order = r.spaces.front().group.size();
    if (o.sharded || o.shard_count > 1)
        r.summary.shard = std::to_string(o.shard_index + 1) + "/" + std::to_string(o.shard_count);
    double total = 0;
    for (const Space& sp : r.spaces)
        total += sp.assignments();
    r.summary.assignments = total;
    std::string method = t.method;
    std::vector<std::vector<Assignment>> classes(r.spaces.size());
    if (method == "exhaustive" && total > EXHAUSTIVE_LIMIT)
        throw InputError(t.file, "/search/method",
                         "an exhaustive search of " + std::to_string(static_cast<long>(total)) +
                             " assignments is past the " +
                             std::to_string(static_cast<long>(EXHAUSTIVE_LIMIT)) +
                             " this version enumerates; use \"evolutionary\"");
    if (method != "evolutionary" && total <= EXHAUSTIVE_LIMIT) {
        std::size_t count = 0;
        for (std::size_t p = 0; p < r.spaces.size(); ++p) {
            classes[p] = r.spaces[p].classes();
            count += classes[p].size();
        }
        method = method == "auto" && static_cast<long>(count) > t.evaluations ? "evolutionary"
                                                                              : "exhaustive";
        if (method == "exhaustive")
            r.summary.classes = count;
    } else {
        method = "evolutionary";
    }
    r.summary.method = method;
    if (o.say)
        o.say(t.name + ": " + std::to_string(r.spaces.size()) + " parameter combination" +
              (r.spaces.size() > 1 ? "s" : "") + ", " +
              std::to_string(r.spaces.front().sites.size()) + " crossings per cell, " +
              std::to_string(r.summary.group_order) + " symmetries, " +
              (method == "exhaustive" ? std::to_string(r.summary.classes) + " classes: exhaustive"
                                      : std::string("evolutionary search")));
    if (method == "exhaustive") {
        struct Item {
            std::size_t param, order;
        };
        std::vector<Item> items;
        std::size_t index = 0;
        for (std::size_t p = 0; p < classes.size(); ++p)
            for (std::size_t k = 0; k < classes[p].size(); ++k, ++index)
                if (static_cast<int>(index % static_cast<std::size_t>(o.shard_count)) ==
                    o.shard_index)
                    items.push_back({p, k});
        r.ranked.resize(items.size());
        parallel_for(items.size(), threads, [&](std::size_t i) {
            const Item& it = items[i];
            r.ranked[i] =
                candidate_of(t, r.spaces[it.param], s.bases[it.param], classes[it.param][it.order],
                             it.param, it.order, s.combos[it.param].labels);
        });
    } else {
        const long per = std::max<long>(50, t.evaluations / static_cast<long>(r.spaces.size()));
        for (std::size_t p = 0; p < r.spaces.size(); ++p) {
            if (static_cast<int>(p % static_cast<std::size_t>(o.shard_count)) != o.shard_index)
                continue;
            auto found = evolve(t, r.spaces[p], s.bases[p], p, s.combos[p].labels, per, threads, o);
            r.summary.classes += found.size();
            for (auto& c : found)
                r.ranked.push_back(std::move(c));
        }
    }
    r.summary.evaluations = r.ranked.size();
    for (const Candidate& c : r.ranked) {
        r.summary.failed += c.profile.ok ? 0 : 1;
        r.summary.refused += c.refused.empty() ? 0 : 1;
    }
    rank(t, r.ranked);
    r.summary.screen_seconds = seconds_since(t0);
    return r;
}

void verify(const Target& t, Result& r, const Options& o) {
    auto t0 = std::chrono::steady_clock::now();
    const int threads = thread_count(o);
    std::vector<Candidate> done, refused;
    std::size_t next = 0, limit = 0; // the screening's refusals are ranked last
    while (limit < r.ranked.size() && r.ranked[limit].refused.empty())
        ++limit;
    while (done.size() < static_cast<std::size_t>(t.verify) && next < limit) {
        std::size_t want = static_cast<std::size_t>(t.verify) - done.size();
        std::size_t end = std::min(limit, next + want);
        std::vector<Candidate> batch(r.ranked.begin() + static_cast<std::ptrdiff_t>(next),
                                     r.ranked.begin() + static_cast<std::ptrdiff_t>(end));
        next = end;
        parallel_for(batch.size(), threads, [&](std::size_t i) {
            Candidate& c = batch[i];
            c.verified = true;
            design::Design d;
            try {
                d = design::parse_design(design_json(t, r, c), t.base_file);
                gcode::CompileResult cr = job::compile(d);
                c.print_time_s = cr.gcode.motion_time_s;
                c.filament_g = cr.gcode.filament_g;
                c.channels = 0;
                for (const auto& x : cr.graph.crossings)
                    c.channels += x.type == design::ConnectionType::Sliding ? 1 : 0;
            } catch (const InputError& e) {
                c.refused = e.what();
                return;
            }
            // Finite strain: one preview per strain, at the terms' directions.
            std::map<double, std::vector<std::size_t>> by_strain;
            for (std::size_t k = 0; k < t.terms.size(); ++k)
                if (t.terms[k].kind == Term::Kind::FiniteModulus)
                    by_strain[t.terms[k].strain].push_back(k);
            c.finite.assign(t.terms.size(), {});
            for (const auto& [strain, terms] : by_strain) {
                sim::HomogenizationOptions ho;
                ho.strain = strain;
                ho.model.threads = 1;
                for (std::size_t k : terms)
                    ho.thetas_deg.push_back(t.terms[k].theta_deg);
                sim::HomogenizationResult hr;
                try {
                    hr = job::preview(d, ho);
                } catch (const Error& e) {
                    hr.converged = false;
                    hr.reason = e.what();
                }
                for (std::size_t q = 0; q < terms.size(); ++q) {
                    FiniteValue& f = c.finite[terms[q]];
                    const sim::DirectionSample* smp = nullptr;
                    for (const auto& sample : hr.samples) {
                        double dt = std::fmod(std::abs(sample.theta_deg - ho.thetas_deg[q]), 180.0);
                        if (std::min(dt, 180 - dt) < 1e-6)
                            smp = &sample;
                    }
                    f.converged = smp && smp->converged;
                    f.e_n_per_mm = smp ? smp->e_n_per_mm : 0;
                    f.model = smp ? smp->model : "";
                    f.reason = smp ? smp->reason : hr.reason;
                    c.residuals[terms[q]] =
                        f.converged ? log_residual(std::max(f.e_n_per_mm, 1e-12), t.terms[terms[q]])
                                    : 1e6;
                }
            }
            finish_distance(t, c);
        });
        for (Candidate& c : batch) {
            if (!c.refused.empty()) {
                ++r.summary.refused;
                refused.push_back(std::move(c));
            } else {
                done.push_back(std::move(c));
            }
        }
    }
    rank(t, done);
    std::vector<Candidate> ranked = std::move(done);
    for (std::size_t i = next; i < limit; ++i)
        ranked.push_back(std::move(r.ranked[i]));
    for (auto& c : refused)
        ranked.push_back(std::move(c));
    for (std::size_t i = limit; i < r.ranked.size(); ++i)
        ranked.push_back(std::move(r.ranked[i]));
    r.ranked = std::move(ranked);
    // The Pareto front among the verified: distance against the secondary objective.
    r.pareto.clear();
    for (std::size_t i = 0; i < r.ranked.size() && r.ranked[i].verified; ++i) {
        const Candidate& a = r.ranked[i];
        auto sec = [&](const Candidate& c) {
            return t.secondary == Secondary::PrintTime ? c.print_time_s
                                                       : static_cast<double>(c.channels);
        };
        bool dominated = false;
        for (std::size_t j = 0; j < r.ranked.size() && r.ranked[j].verified && !dominated; ++j) {
            const Candidate& b = r.ranked[j];
            dominated = j != i && b.distance <= a.distance && sec(b) <= sec(a) &&
                        (b.distance < a.distance || sec(b) < sec(a));
        }
        if (!dominated)
            r.pareto.push_back(i);
    }
    r.summary.verify_seconds = seconds_since(t0);
}

} // namespace pdw::inverse

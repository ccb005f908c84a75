#include "sim/newton.hpp"

#include "core/text.hpp"

#include <chrono>
#include <cmath>

namespace pdw::sim {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}
bool same_pattern(const SparsePattern& a, const SparsePattern& b) {
    return a.n == b.n && a.col_start == b.col_start && a.row == b.row;
}
bool finite(const std::vector<double>& v) {
    for (double x : v)
        if (!std::isfinite(x))
            return false;
    return true;
}
// y = A x for the symmetric matrix stored as its upper triangle.
void sym_matvec(const SparsePattern& p, const std::vector<double>& a, const std::vector<double>& x,
                std::vector<double>& y) {
    y.assign(p.n, 0.0);
    for (std::size_t c = 0; c < p.n; ++c)
        for (int k = p.col_start[c]; k < p.col_start[c + 1]; ++k) {
            std::size_t r = static_cast<std::size_t>(p.row[k]);
            y[r] += a[k] * x[c];
            if (r != c)
                y[c] += a[k] * x[r];
        }
}

} // namespace

std::string WorkBudget::exhausted() const {
    if (used >= max_iterations)
        return "the work budget of " + std::to_string(max_iterations) +
               " Newton iterations is spent";
    if (max_seconds > 0 && seconds_since(start) > max_seconds)
        return "the time budget of " + format_sci(max_seconds, 2) + " s is spent";
    return {};
}

std::string Stability::describe() const {
    if (stable && !neutral)
        return "positive definite";
    if (stable)
        return "positive semi-definite (neutral mode, lowest eigenvalue " + format_sci(lowest, 2) +
               " of the lumped scale)";
    return "indefinite (lowest eigenvalue " + format_sci(lowest, 2) + " of the lumped scale)";
}

// The lowest mode of the pencil (H, D) when H itself does not factorise: the smallest shift
// mu (a power of ten, then refined by bisection to within a factor 1.33) at which H + mu D
// does, then inverse iteration on that factor, which converges to the eigenvalue nearest -mu:
// the lowest. The Rayleigh quotient of the result decides.
Stability assess_stability(SparseSolver& chol, const SparsePattern& p, const std::vector<double>& h,
                           const std::vector<double>& d, double neutral_eigenvalue,
                           StabilityDetail detail) {
    Stability st;
    const std::size_t n = p.n;
    st.factorizations = 1;
    if (chol.factorize(h, {})) {
        st.stable = true;
        return st;
    }
    std::vector<double> shift(n);
    double factored_at = -1; // the shift of the factor in hand (-1: none, the last one failed)
    auto factor_at = [&](double mu) {
        for (std::size_t i = 0; i < n; ++i)
            shift[i] = mu * d[i];
        const bool ok = chol.factorize(h, shift);
        ++st.factorizations;
        factored_at = ok ? mu : -1;
        return ok;
    };
    // The smallest positive-definite shift, to within a factor 100^(1/8) = 1.8: a ladder of
    // factors of 100 (a factorisation each), then three bisections in its logarithm. Inverse
    // iteration from it finds the lowest mode whatever the shift's precision (its Rayleigh
    // quotient is the eigenvalue); the precision only sets how fast.
    // H + neutral D indefinite: the lowest eigenvalue of (H, D) is below -neutral, which is
    // all a verdict needs (one factorisation instead of the ladder and inverse iteration).
    if (detail == StabilityDetail::Verdict && !factor_at(neutral_eigenvalue)) {
        st.lowest = -neutral_eigenvalue;
        return st;
    }
    double hi = 1e-16;
    while (!factor_at(hi)) {
        hi *= 100;
        if (hi > 1e8) {
            st.lowest = -1e8;
            return st;
        }
    }
    double lo = hi / 100;
    for (int k = 0; k < 3 && hi > 1e-16; ++k) {
        double mid = std::sqrt(lo * hi);
        (factor_at(mid) ? hi : lo) = mid;
    }
    if (factored_at != hi)
        factor_at(hi); // the factor inverse iteration uses (unless the last bisection left it)
    std::vector<double> v(n), w, Hv;
    unsigned seed = 2891336453u;
    for (std::size_t i = 0; i < n; ++i) {
        seed = seed * 1664525u + 1013904223u;
        v[i] = ((seed >> 8) & 0xffff) / 32767.5 - 1.0;
    }
    double rho = 0, prev = 1e300;
    for (int it = 0; it < 60; ++it) {
        for (std::size_t i = 0; i < n; ++i)
            v[i] *= d[i];
        chol.solve(v, w);
        double nd = 0;
        for (std::size_t i = 0; i < n; ++i)
            nd += w[i] * w[i] * d[i];
        nd = std::sqrt(nd);
        if (!(nd > 0) || !std::isfinite(nd))
            break;
        for (std::size_t i = 0; i < n; ++i)
            v[i] = w[i] / nd;
        sym_matvec(p, h, v, Hv);
        rho = 0;
        for (std::size_t i = 0; i < n; ++i)
            rho += v[i] * Hv[i]; // v^T D v = 1
        if (it > 4 && std::abs(rho - prev) <= 1e-6 * std::abs(rho) + 1e-18)
            break;
        prev = rho;
    }
    st.lowest = rho;
    st.mode = std::move(v);
    st.shift = hi;
    st.neutral = rho >= -neutral_eigenvalue;
    st.stable = st.neutral;
    return st;
}

namespace {

// The second-order field of Koiter's asymptotic path x(a) = x + a v + a^2 w out of the
// stationary point x along its lowest mode v: K w = -1/2 E'''[v, v, .], the third derivative
// by a central difference of gradients over 0.01 of the mode's largest entry (`g` the gradient
// at x), K the shifted positive-definite factor H + mu D that assess_stability() leaves in
// `chol`; w made D-orthogonal to v. Empty where the solve fails. Moves f back to x.
std::vector<double> second_order_field(Objective& f, SparseSolver& chol,
                                       const std::vector<double>& v, double vmax,
                                       const std::vector<double>& g) {
    const std::size_t n = f.size();
    const double h = 0.01 / vmax;
    std::vector<double> x, trial(n), gp, gm, hess, rhs(n), w, d;
    f.get(x);
    for (std::size_t i = 0; i < n; ++i)
        trial[i] = x[i] + h * v[i];
    f.set(trial);
    f.derivatives(gp, hess);
    for (std::size_t i = 0; i < n; ++i)
        trial[i] = x[i] - h * v[i];
    f.set(trial);
    f.derivatives(gm, hess);
    f.set(x);
    for (std::size_t i = 0; i < n; ++i)
        rhs[i] = -0.5 * (gp[i] + gm[i] - 2 * g[i]) / (h * h);
    if (!chol.solve(rhs, w) || !finite(w))
        return {};
    f.scale(d);
    double vdw = 0;
    for (std::size_t i = 0; i < n; ++i)
        vdw += v[i] * d[i] * w[i]; // v^T D v = 1
    for (std::size_t i = 0; i < n; ++i)
        w[i] -= vdw * v[i];
    return w;
}

} // namespace

// At a stationary point whose Hessian is indefinite (a symmetric state that must buckle), step
// along its lowest mode v: the amplitude a the first of 0.1, 0.05, ... (of the mode's largest
// entry) that lowers the energy, then doubled for as long as the energy keeps falling (the
// buckled amplitude is often far beyond the first trial: on the 50 x 50 pull Newton otherwise
// crawls there in ~30 regularised steps); the + sign first.
// With `second_order`, along Koiter's path x + a v + a^2 w instead (second_order_field), the
// amplitude then refined to the vertex of the parabola through the last three: along the
// mode alone the energy soon rises with the stretching the deflection causes, which the
// in-plane DoFs, left behind, do not relax. On the 20 x 20 pull the mode alone stopped at
// 0.2 mm (7.7e-5 of the 0.0237 N mm the buckling releases) and Newton took 15 more
// iterations; the path reaches 3.2 mm (0.0177 N mm) and Newton 4. Where the path gives no
// decrease, the mode alone.
bool NewtonSolver::escape_saddle(Objective& f, const std::vector<double>& v,
                                 const std::vector<double>& g, bool second_order) {
    const std::size_t n = f.size();
    if (v.size() != n)
        return false;
    double vmax = 0;
    for (double e : v)
        vmax = std::max(vmax, std::abs(e));
    if (!(vmax > 0))
        return false;
    std::vector<double> x, trial(n);
    f.get(x);
    const double e0 = f.value();
    std::vector<double> w;
    if (second_order)
        w = second_order_field(f, checker(), v, vmax, g);
    auto point_at = [&](double a) { // into `trial`
        for (std::size_t i = 0; i < n; ++i)
            trial[i] = x[i] + a * v[i] + (w.empty() ? 0.0 : a * a * w[i]);
    };
    auto energy_at = [&](double a) {
        point_at(a);
        const double e = f.value_at(trial);
        return std::isfinite(e) ? e : INFINITY;
    };
    for (;;) {
        for (double sign : {1.0, -1.0})
            for (double a = 0.1 / vmax; a > 1e-9 / vmax; a *= 0.5) {
                double e = energy_at(sign * a);
                if (!(e < e0 - 1e-15 * std::abs(e0)))
                    continue;
                double a_prev = a / 2, e_prev = w.empty() ? e0 : energy_at(sign * a_prev),
                       e_next = e;
                for (int k = 0; k < 12; ++k) { // further along while it pays
                    e_next = energy_at(sign * 2 * a);
                    if (!(e_next < e))
                        break;
                    a_prev = a;
                    e_prev = e;
                    a *= 2;
                    e = e_next;
                }
                // On the path: the vertex of the parabola through a/2, a, 2a, which bracket
                // the minimum where the energy rose again.
                const double a0 = a_prev, a2 = 2 * a;
                const double den = (a - a0) * (e - e_next) - (a - a2) * (e - e_prev);
                if (!w.empty() && e_next >= e && den != 0) {
                    const double vertex = a - 0.5 *
                                                  ((a - a0) * (a - a0) * (e - e_next) -
                                                   (a - a2) * (a - a2) * (e - e_prev)) /
                                                  den;
                    if (vertex > a0 && vertex < a2 && energy_at(sign * vertex) < e)
                        a = vertex;
                }
                point_at(sign * a);
                f.set(trial);
                f.accept();
                return true;
            }
        if (w.empty())
            return false;
        w.clear(); // no decrease along the path: along the mode alone
    }
}

bool NewtonSolver::known_saddle(const Stability& saddle, const std::vector<double>& h,
                                const std::vector<double>& d, int& factorizations) {
    const std::size_t n = d.size();
    if (saddle.stable || saddle.mode.size() != n || !(saddle.shift > 0))
        return false;
    // Indefinite here (a minimum is never taken for a saddle on the hint's word), and H + mu D
    // positive definite: the factor second_order_field() solves with, as assess_stability()
    // would leave it.
    ++factorizations;
    if (checker().factorize(h, {}))
        return false;
    std::vector<double> shift(n);
    for (std::size_t i = 0; i < n; ++i)
        shift[i] = saddle.shift * d[i];
    ++factorizations;
    return checker().factorize(h, shift);
}

void NewtonSolver::prepare(const Objective& f, LinearSolverKind kind) {
    m_solution.factored = false; // every caller factorises next
    if (!m_chol || m_chol->kind() != kind || !same_pattern(m_pattern, f.pattern())) {
        m_pattern = f.pattern();
        m_chol = std::make_unique<SparseSolver>(kind);
        m_chol->analyze(m_pattern);
        m_check.reset();
    }
}

bool NewtonSolver::solve_linear(const Objective& f, LinearSolverKind kind,
                                const std::vector<double>& h, const std::vector<double>& b,
                                std::vector<double>& x) {
    prepare(f, kind);
    if (!m_chol->factorize(h, {}) || !m_chol->solve(b, x))
        return false;
    return finite(x);
}

// What decides definiteness: the step's own factorisation, or a direct one beside it.
SparseSolver& NewtonSolver::checker() {
    if (is_direct(m_chol->kind()))
        return *m_chol;
    if (!m_check) {
        m_check = std::make_unique<SparseSolver>();
        m_check->analyze(m_pattern);
    }
    return *m_check;
}

Stability NewtonSolver::stability(const Objective& f, LinearSolverKind kind,
                                  const std::vector<double>& h, const std::vector<double>& d,
                                  double neutral_eigenvalue, StabilityDetail detail) {
    prepare(f, kind);
    return assess_stability(checker(), m_pattern, h, d, neutral_eigenvalue, detail);
}

NewtonReport NewtonSolver::solve(Objective& f, const NewtonOptions& o) {
    NewtonReport rep;
    prepare(f, o.linear_solver);
    const bool line_search = o.line_search && !o.naive;
    const bool regularize = o.regularize && !o.naive;
    std::vector<double> x, g, d, shift, dx, trial;
    std::vector<double>& h = m_hessian; // kept across solves: 51 MB of fresh pages per load
                                        // step at the 100 x 100 pull's size otherwise
    double mu = 0;
    // The Hessian is not positive definite: regularise more, or say why not (`refusal` when
    // regularisation is off). False: stop with rep.reason.
    auto more_regularisation = [&](const std::string& refusal) {
        if (!regularize) {
            rep.reason = refusal;
            return false;
        }
        mu = mu == 0 ? o.mu_min : mu * 10;
        if (mu > o.mu_max) {
            rep.reason = "the Hessian stays indefinite under regularisation";
            return false;
        }
        return true;
    };
    const std::size_t n = f.size();
    auto factorize_at = [&](double m) {
        shift.assign(n, 0.0);
        if (m > 0)
            for (std::size_t i = 0; i < n; ++i)
                shift[i] = m * d[i];
        auto tf = Clock::now();
        const bool ok = m_chol->factorize(h, m > 0 ? shift : std::vector<double>{});
        ++rep.factorizations;
        rep.factor_s += seconds_since(tf);
        return ok;
    };
    // Where the unshifted Hessian fails, the lowest rung mu_min * 10^k of the ladder of shifts
    // at which H + mu D factorises, its factor left in hand. Climbing from k = 0 took a
    // factorisation per rung (the 100 x 100 pull's steps at 50-70 % climbed five rungs each);
    // the search starts a rung below where the last one ended (this solve's, or through
    // regularisation_memory an earlier one's on the load path) and climbs from there while
    // rungs fail, or goes down in doubling strides then bisects while they factorise. The rung
    // is the climb's (H + mu D is positive definite for every mu above a threshold), and so
    // are mu's values, bit for bit. False: none up to mu_max.
    int last_rung = o.regularisation_memory ? *o.regularisation_memory : -1;
    auto rung_mu = [&](int k) {
        double m = o.mu_min;
        for (int i = 0; i < k; ++i)
            m *= 10;
        return m;
    };
    auto lowest_rung = [&] {
        int k = std::max(0, last_rung - 1);
        if (rung_mu(k) > o.mu_max)
            k = 0;
        int found = k;
        if (!factorize_at(rung_mu(k))) {
            do {
                if (rung_mu(++k) > o.mu_max)
                    return false;
            } while (!factorize_at(rung_mu(k)));
            found = k;
        } else {
            int lo = -1, step = 1, last = k; // lo: the highest rung known to fail
            while (found > 0 && lo < 0) {
                const int t = std::max(0, found - step);
                last = t;
                if (factorize_at(rung_mu(t))) {
                    found = t;
                    step *= 2;
                } else {
                    lo = t;
                }
            }
            while (lo >= 0 && found - lo > 1) {
                const int t = (lo + found) / 2;
                last = t;
                (factorize_at(rung_mu(t)) ? found : lo) = t;
            }
            if (last != found)
                factorize_at(rung_mu(found)); // the factor of the rung found
        }
        mu = rung_mu(found);
        last_rung = found;
        if (o.regularisation_memory)
            *o.regularisation_memory = found;
        return true;
    };
    if (n == 0) {
        rep.converged = true;
        rep.energy = f.value();
        rep.reason = "no free DoFs";
        return rep;
    }
    double accepted_energy = NAN; ///< the current state's energy where the line search knows it
    int floor_steps = 0;
    double last_step = 1e300, x_scale = 1;
    // Chord steps: whether they may pay here, whether the factor in hand is an unshifted one
    // of this solve (then the next step is not regularised either), and what the last step did.
    const bool chord_allowed =
        is_direct(o.linear_solver) &&
        m_chol->factor_flops() >
            o.chord_above_flops_per_entry * static_cast<double>(m_pattern.row.size());
    bool factor_reusable = false, last_chord = false;
    double last_alpha = 0;
    f.get(x);
    for (double v : x)
        x_scale = std::max(x_scale, std::abs(v));
    for (int it = 0;; ++it) {
        auto t0 = Clock::now();
        f.derivatives(g, h);
        rep.assembly_s += seconds_since(t0);
        rep.residual = f.residual(g);
        rep.residual_history.push_back(rep.residual);
        // The energy here is the accepted trial's, already evaluated by the line search (the
        // frame update after it changes the charts, not the state's energy).
        rep.energy = std::isfinite(accepted_energy) ? accepted_energy : f.value();
        accepted_energy = NAN;
        rep.iterations = it;
        // No tolerance below what round-off lets the residual reach at this state.
        rep.tolerance = std::max(o.force_tolerance_n, 16 * f.roundoff_residual());
        // Below the requested tolerance: done. Between it and the round-off floor: keep
        // refining (each step also corrects the solve's own error in the soft modes, which the
        // residual hardly shows) until the step is at round-off or five steps were taken.
        bool done = rep.residual <= o.force_tolerance_n;
        if (!done && rep.residual <= rep.tolerance) {
            done = floor_steps >= 5 || (floor_steps > 0 && last_step <= 1e-12 * x_scale);
            ++floor_steps;
        }
        if (!std::isfinite(rep.residual) || !finite(h)) {
            rep.reason = "the energy is not finite (a strand collapsed to zero length or "
                         "folded back on itself)";
            return rep;
        }
        if (o.budget) {
            std::string spent = o.budget->exhausted();
            if (!spent.empty()) {
                rep.reason = spent + " (residual " + format_sci(rep.residual, 2) + " N)";
                return rep;
            }
            ++o.budget->used;
        }
        f.scale(d);
        if (done && (o.require_positive_definite && !o.naive)) {
            // A minimum only where the Hessian is positive definite up to neutral modes.
            Stability st;
            if (it == 0 && o.saddle && known_saddle(*o.saddle, h, d, rep.factorizations)) {
                st = *o.saddle;
            } else {
                st = assess_stability(checker(), m_pattern, h, d, o.neutral_eigenvalue);
                rep.factorizations += st.factorizations;
            }
            if (st.stable) {
                // Stable without a neutral mode: the first, unshifted factorisation succeeded
                // and is the one in hand.
                if (!st.neutral) {
                    m_solution.factored = true;
                    f.get(m_solution.x);
                }
                rep.converged = true;
                rep.stability = st.describe();
                rep.reason = "residual below tolerance at a " + st.describe() + " Hessian";
                return rep;
            }
            // A stationary point that is not a minimum: a symmetric state that must buckle.
            if (rep.perturbations >= o.max_perturbations) {
                rep.reason = "stationary but unstable (" + st.describe() + ") after " +
                             std::to_string(rep.perturbations) + " negative-curvature steps";
                return rep;
            }
            ++rep.perturbations;
            factor_reusable = false;
            if (!escape_saddle(f, st.mode, g, o.second_order_escape))
                f.perturb(o.perturbation, static_cast<unsigned>(rep.perturbations));
            mu = 0;
            continue;
        }
        // Close to convergence, where a factorisation costs more than an assembly: a step with
        // the previous iteration's factor (a chord step) where the last step predicts it lands
        // below the tolerance, or where the last chord step contracted by 10x or more.
        bool chord = false;
        if (chord_allowed && factor_reusable && mu == 0 && !done && last_alpha == 1) {
            // The factor is an earlier iteration's: the history holds the last one's residual.
            const auto& history = rep.residual_history;
            const double rate = rep.residual / history[history.size() - 2];
            chord = rate * rep.residual <= 0.5 * o.force_tolerance_n || (last_chord && rate <= 0.1);
        }
        last_chord = chord;
        if (chord)
            ++rep.chord_steps;
        // Otherwise factorise, regularising when the Hessian is not positive definite (the
        // loop ends at a factor or returns).
        while (!chord) {
            const bool ok = factorize_at(mu);
            if (ok) {
                factor_reusable = mu == 0;
                break;
            }
            factor_reusable = false;
            if (mu == 0 && regularize && is_direct(o.linear_solver)) {
                if (lowest_rung())
                    break; // factor_reusable stays false: a shifted factor
                rep.reason = "the Hessian stays indefinite under regularisation";
                return rep;
            }
            if (!more_regularisation(std::string("the Hessian is not positive definite (") +
                                     (o.naive ? "plain Newton" : "Newton without regularisation") +
                                     " stops here)"))
                return rep;
        }
        if (done) { // plain Newton or no definiteness required
            rep.converged = true;
            rep.reason = "residual below tolerance";
            return rep;
        }
        if (it >= o.max_iterations) {
            rep.reason = "no convergence in " + std::to_string(o.max_iterations) +
                         " Newton iterations (residual " + format_sci(rep.residual, 2) +
                         " N, tolerance " + format_sci(rep.tolerance, 2) + " N)";
            return rep;
        }
        if (mu > 0)
            ++rep.regularized_steps;
        for (auto& v : g)
            v = -v;
        auto ts = Clock::now();
        const bool solved = m_chol->solve(g, dx);
        rep.solve_s += seconds_since(ts);
        if (!solved) { // conjugate gradients met negative curvature: not positive definite
            if (!more_regularisation("the Hessian is not positive definite (conjugate gradients "
                                     "met negative curvature; no regularisation)"))
                return rep;
            continue;
        }
        double slope = 0;
        for (std::size_t i = 0; i < n; ++i)
            slope -= g[i] * dx[i]; // g holds -gradient
        f.get(x);
        if (!line_search) {
            for (std::size_t i = 0; i < n; ++i)
                x[i] += dx[i];
            f.set(x);
            f.accept();
            continue;
        }
        if (!(slope < 0)) { // not a descent direction: regularise more
            if (!regularize) {
                rep.reason = "the Newton step is not a descent direction (no regularisation)";
                return rep;
            }
            mu = std::max(o.mu_min, mu * 10);
            continue;
        }
        double e0 = rep.energy, alpha = 1;
        bool accepted = false;
        trial.resize(n);
        for (int k = 0; k <= o.max_halvings; ++k, alpha *= 0.5) {
            for (std::size_t i = 0; i < n; ++i)
                trial[i] = x[i] + alpha * dx[i];
            double e = f.value_at(trial);
            // Armijo, with a round-off allowance near convergence (energy differences below
            // ~1e-13 relative are noise).
            if (std::isfinite(e) && e <= e0 + o.armijo * alpha * slope + 1e-13 * std::abs(e0)) {
                accepted = true;
                accepted_energy = e;
                break;
            }
        }
        if (!accepted && chord) { // no decrease along the chord step: factorise here instead
            factor_reusable = false;
            continue;
        }
        if (!accepted) {
            if (regularize && mu < o.mu_max) {
                mu = std::max(o.mu_min, mu * 10);
                continue;
            }
            rep.reason = "the line search found no decrease";
            return rep;
        }
        last_alpha = alpha;
        last_step = 0;
        for (std::size_t i = 0; i < n; ++i)
            last_step = std::max(last_step, std::abs(trial[i] - x[i]));
        f.set(trial);
        f.accept();
        mu = factor_reusable ? 0 : mu / 10; // unshifted: no regularisation next
        if (mu < o.mu_min)
            mu = 0;
    }
}

bool NewtonSolver::at_solution(const Objective& f) const {
    if (!m_solution.factored || !m_chol || !same_pattern(m_pattern, f.pattern()))
        return false;
    std::vector<double> x;
    f.get(x);
    return x == m_solution.x;
}

bool NewtonSolver::solve_at_solution(const Objective& f, const std::vector<double>& b,
                                     std::vector<double>& x) {
    if (!at_solution(f) || b.size() != m_solution.x.size())
        return false;
    return checker().solve(b, x) && finite(x);
}

const std::string& NewtonSolver::ordering() const {
    static const std::string none;
    return m_chol ? m_chol->ordering() : none;
}

NewtonReport solve_equilibrium(Objective& f, const NewtonOptions& options) {
    NewtonSolver s;
    return s.solve(f, options);
}

} // namespace pdw::sim

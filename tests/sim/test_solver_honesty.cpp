// The solver's promises: it always stops, it calls a state converged only where the Hessian is
// positive definite (up to neutral modes), and its tolerance never sits below round-off.
#include "sim/linear_solver.hpp"
#include "sim/network.hpp"
#include "sim/newton.hpp"
#include "sim/simulate.hpp"
#include "sim_fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

namespace pdw::sim {
namespace {

const Section SEC{};
const double EI = SEC.youngs_modulus_mpa * SEC.i_in_plane();

// Complete elliptic integral of the first kind K(m = p^2), by the arithmetic-geometric mean.
double elliptic_k(double p) {
    double a = 1, b = std::sqrt(1 - p * p);
    for (int i = 0; i < 30; ++i) {
        double an = (a + b) / 2;
        b = std::sqrt(a * b);
        a = an;
    }
    return PI / (2 * a);
}

// Tip deflection of the clamped-free elastica at P = factor * P_cr: P / P_cr = (2 K(p) / pi)^2
// and the lateral tip deflection is 2 p L / K(p).
double elastica_tip(double factor, double L) {
    double lo = 0, hi = 0.999;
    for (int i = 0; i < 100; ++i) {
        double mid = (lo + hi) / 2;
        double f = std::pow(2 * elliptic_k(mid) / PI, 2);
        (f < factor ? lo : hi) = mid;
    }
    return 2 * lo * L / elliptic_k(lo);
}

// A clamped-free column of N edges, held up to the support (x = 0), pushed axially.
SimulationResult column(int N, double factor, const char* model, int steps = 5,
                        const SimulationOptions& options = {}) {
    const double L = 20, h = L / N;
    const double pcr = PI * PI * EI / (4 * L * L);
    char buf[1024];
    std::snprintf(buf, sizeof buf, R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "col",
      "interpolation": "polyline", "points": [[%.17g, 0], [20, 0]]}],
      "simulation": {"max_edge_mm": %.17g, "steps": %d, "model": "%s",
        "fix": [{"region": {"min_mm": [-1, -1], "max_mm": [0, 1]}}],
        "axial_forces": [{"strand": "col", "end": "end", "force_N": %.17g, "guided": false}]}})",
                  -h / 2, h * 1.000001, steps, model, -factor * pcr);
    auto d = design::parse_design(buf, "column.json");
    auto g = design::build_strand_graph(d);
    return simulate(g, *d.simulation, SEC, options);
}

// The upper triangle of a tridiagonal n x n matrix.
SparsePattern chain_pattern(int n) {
    SparsePattern p;
    p.n = static_cast<std::size_t>(n);
    p.col_start.push_back(0);
    for (int c = 0; c < n; ++c) {
        if (c > 0)
            p.row.push_back(c - 1);
        p.row.push_back(c);
        p.col_start.push_back(static_cast<int>(p.row.size()));
    }
    return p;
}

double lateral_tip(const SimulationResult& r) {
    Vec3 tip = r.network->vertex_position(r.network->rods()[0].v.back());
    return std::hypot(tip.y, tip.z);
}

// Just past the critical load the negative eigenvalue of the straight column is tiny against
// the lumped scale (~1e-12 at 2000 edges): a shift of 1e-10 D hid it and the straight column
// came back as converged. Every resolution must buckle, and to the elastica's deflection
// (within 2 %, 10 % at 20 edges: the discretisation and the clamp edge).
TEST(SolverHonesty, EulerColumnsBuckleAtEveryResolution) {
    for (int N : {20, 100, 500, 2000})
        for (double factor : {1.01, 1.05, 1.2}) {
            auto r = column(N, factor, "3d");
            ASSERT_TRUE(r.converged) << N << " edges, " << factor << " P_cr: " << r.reason;
            double exact = elastica_tip(factor, 20);
            // At 20 edges the discrete critical load is 0.3 % off, a large part of 1 %.
            const double tol = N == 20 ? 0.1 : 0.02;
            EXPECT_NEAR(lateral_tip(r), exact, tol * exact)
                << N << " edges at " << factor << " P_cr (straight column returned?)";
            EXPECT_EQ(r.stability.rfind("positive", 0), 0u) << r.stability;
        }
}

// Every linear solver under Newton reaches the same buckled column (the elastica's deflection,
// and the default's to 1e-6): the direct ones decide definiteness by their own factorisation,
// conjugate gradients by negative curvature in its steps and a direct check at the end.
TEST(SolverHonesty, EveryLinearSolverBucklesTheColumnTheSameWay) {
    const double exact = elastica_tip(1.2, 20);
    double reference = 0;
    for (auto kind : {LinearSolverKind::CholmodSimplicial, LinearSolverKind::CholmodSimplicialOnly,
                      LinearSolverKind::CholmodSupernodal, LinearSolverKind::EigenLdlt,
                      LinearSolverKind::ConjugateGradient}) {
        SimulationOptions o;
        o.newton.linear_solver = kind;
        auto r = column(100, 1.2, "3d", 5, o);
        ASSERT_TRUE(r.converged) << linear_solver_name(kind) << ": " << r.reason;
        EXPECT_EQ(r.stability.rfind("positive", 0), 0u) << r.stability;
        const double tip = lateral_tip(r);
        EXPECT_NEAR(tip, exact, 0.02 * exact) << linear_solver_name(kind);
        if (kind == LinearSolverKind::CholmodSimplicial)
            reference = tip;
        EXPECT_NEAR(tip, reference, 1e-6 * reference) << linear_solver_name(kind);
    }
}

// Plain Newton and each strategy taken away on its own: the column past P_cr needs the
// negative-curvature step (without it the straight column is a saddle it stops at), and the
// report says so in words.
TEST(SolverHonesty, TheColumnPastCriticalNeedsTheNegativeCurvatureStep) {
    SimulationOptions no_escape;
    no_escape.newton.max_perturbations = 0;
    auto r = column(100, 1.2, "3d", 5, no_escape);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("stationary but unstable"), std::string::npos) << r.reason;
    SimulationOptions no_reg;
    no_reg.newton.regularize = false;
    no_reg.max_step_halvings = 0;
    auto q = column(100, 1.2, "3d", 5, no_reg);
    if (!q.converged) {
        EXPECT_NE(q.reason.find("not positive definite"), std::string::npos) << q.reason;
    }
}

// The direct kinds refuse an indefinite matrix at the factorisation; all four solve a definite
// one to the same answer.
TEST(SolverHonesty, LinearSolversAgreeAndRefuseIndefinite) {
    const int n = 40;
    const SparsePattern p = chain_pattern(n);
    auto matrix = [&](double diag) {
        std::vector<double> v;
        for (int c = 0; c < n; ++c) {
            if (c > 0)
                v.push_back(-1);
            v.push_back(diag);
        }
        return v;
    };
    std::vector<double> b(n), x, ref;
    for (int i = 0; i < n; ++i)
        b[i] = std::sin(0.3 * i) + 0.1 * i;
    for (auto kind : {LinearSolverKind::CholmodSimplicial, LinearSolverKind::CholmodSimplicialOnly,
                      LinearSolverKind::CholmodSupernodal, LinearSolverKind::EigenLdlt,
                      LinearSolverKind::ConjugateGradient}) {
        SparseSolver s(kind);
        s.analyze(p);
        ASSERT_TRUE(s.factorize(matrix(2.5), {})) << linear_solver_name(kind);
        ASSERT_TRUE(s.solve(b, x)) << linear_solver_name(kind);
        if (ref.empty())
            ref = x;
        for (int i = 0; i < n; ++i)
            EXPECT_NEAR(x[i], ref[i], 1e-8 * (1 + std::abs(ref[i]))) << linear_solver_name(kind);
        // Eigenvalues of tridiag(-1, 1.5, -1) reach 1.5 - 2 cos(pi / (n + 1)) < 0.
        if (is_direct(kind)) {
            EXPECT_FALSE(s.factorize(matrix(1.5), {})) << linear_solver_name(kind);
        }
        LinearSolverKind parsed{};
        ASSERT_TRUE(parse_linear_solver(linear_solver_name(kind), parsed));
        EXPECT_EQ(parsed, kind);
    }
}

// A weighted grid Laplacian plus a small diagonal on side x side unknowns numbered at random:
// its upper pattern, values and the unknown of each grid node.
struct WeightedGrid {
    SparsePattern p;
    std::vector<double> values;
    std::vector<int> label;
};
WeightedGrid weighted_grid(int side, unsigned& seed) {
    const int n = side * side;
    WeightedGrid g;
    g.label.resize(n);
    for (int i = 0; i < n; ++i)
        g.label[i] = i;
    auto rnd = [&] {
        seed = seed * 1664525u + 1013904223u;
        return ((seed >> 8) & 0xffffff) / 16777216.0;
    };
    for (int i = n - 1; i > 0; --i)
        std::swap(g.label[i], g.label[static_cast<int>(rnd() * (i + 1))]);
    std::vector<std::vector<std::pair<int, double>>> cols(n);
    std::vector<double> diag(n, 0.05);
    auto link = [&](int a, int b, double w) {
        int r = std::min(g.label[a], g.label[b]), c = std::max(g.label[a], g.label[b]);
        cols[c].push_back({r, -w});
        diag[g.label[a]] += w;
        diag[g.label[b]] += w;
    };
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            if (x + 1 < side)
                link(y * side + x, y * side + x + 1, 0.5 + rnd());
            if (y + 1 < side)
                link(y * side + x, (y + 1) * side + x, 0.5 + rnd());
        }
    g.p.n = static_cast<std::size_t>(n);
    g.p.col_start.push_back(0);
    for (int c = 0; c < n; ++c) {
        cols[c].push_back({c, diag[c]});
        std::sort(cols[c].begin(), cols[c].end());
        for (auto [r, v] : cols[c]) {
            g.p.row.push_back(r);
            g.values.push_back(v);
        }
        g.p.col_start.push_back(static_cast<int>(g.p.row.size()));
    }
    return g;
}

// A system large enough for METIS to be tried and numbered at random (so the fill-reducing order is
// far from the identity and CHOLMOD factorises a permuted copy): every kind solves A + diag(shift)
// to a residual of round-off, refactorised with new values and shifts on the same analysis.
TEST(SolverHonesty, PermutedFactorisationsSolveTheSystemAsGiven) {
    const int side = 60, n = side * side;
    unsigned seed = 12345u;
    auto rnd = [&] {
        seed = seed * 1664525u + 1013904223u;
        return ((seed >> 8) & 0xffffff) / 16777216.0;
    };
    const WeightedGrid g = weighted_grid(side, seed);
    const SparsePattern& p = g.p;
    const std::vector<double>& values = g.values;
    const std::vector<int>& label = g.label;
    std::vector<double> b(n), shift(n), x, ax;
    for (int i = 0; i < n; ++i) {
        b[i] = std::sin(0.37 * i) + 0.01 * (i % 17);
        shift[i] = 0.3 * rnd();
    }
    auto residual = [&](const std::vector<double>& vals, const std::vector<double>& sh) {
        ax.assign(n, 0.0);
        for (int c = 0; c < n; ++c)
            for (int k = p.col_start[c]; k < p.col_start[c + 1]; ++k) {
                int r = p.row[k];
                ax[r] += vals[k] * x[c];
                if (r != c)
                    ax[c] += vals[k] * x[r];
            }
        double worst = 0, scale = 0;
        for (int i = 0; i < n; ++i) {
            if (!sh.empty())
                ax[i] += sh[i] * x[i];
            worst = std::max(worst, std::abs(ax[i] - b[i]));
            scale = std::max(scale, std::abs(b[i]));
        }
        return worst / scale;
    };
    std::vector<double> scaled = values;
    for (double& v : scaled)
        v *= 3;
    for (auto kind : {LinearSolverKind::CholmodSimplicial, LinearSolverKind::CholmodSimplicialOnly,
                      LinearSolverKind::CholmodSupernodal, LinearSolverKind::EigenLdlt}) {
        SparseSolver s(kind);
        s.analyze(p);
        if (kind != LinearSolverKind::EigenLdlt) {
            EXPECT_TRUE(s.ordering() == "METIS" || s.ordering() == "AMD") << s.ordering();
            EXPECT_GT(s.factor_nonzeros(), static_cast<double>(p.row.size()));
        }
        ASSERT_TRUE(s.factorize(values, {})) << linear_solver_name(kind);
        ASSERT_TRUE(s.solve(b, x));
        EXPECT_LT(residual(values, {}), 1e-12) << linear_solver_name(kind);
        ASSERT_TRUE(s.factorize(scaled, shift)) << linear_solver_name(kind);
        ASSERT_TRUE(s.solve(b, x));
        EXPECT_LT(residual(scaled, shift), 1e-12) << linear_solver_name(kind);
        // Indefinite: a large negative shift on one unknown.
        std::vector<double> negative(n, 0.0);
        negative[label[n / 2 + side / 2]] = -10;
        EXPECT_FALSE(s.factorize(values, negative)) << linear_solver_name(kind);
    }
}

// Two threads factorise the rows of two halves of the elimination tree at once and the rows
// above them after, as a Schur complement: the factor solves as the one thread's does (the
// same ordering, factorised on one thread after switching) to round-off, on refactorisations
// with new values and shifts; a matrix made indefinite at any unknown (in either half or
// above them) is refused, and the next factorisation is whole again.
TEST(SolverHonesty, TwoThreadFactorisationIsTheOneThreadFactor) {
    unsigned seed = 777u;
    const WeightedGrid g = weighted_grid(70, seed);
    const std::size_t n = g.p.n;
    std::vector<double> b(n), shift(n), scaled = g.values;
    for (std::size_t i = 0; i < n; ++i) {
        b[i] = std::cos(0.21 * static_cast<double>(i));
        shift[i] = 0.01 * static_cast<double>(i % 13);
    }
    for (double& v : scaled)
        v *= 1.7;
    auto differ = [](const std::vector<double>& x, const std::vector<double>& y) {
        double d = 0, scale = 0;
        for (std::size_t i = 0; i < x.size(); ++i) {
            d = std::max(d, std::abs(x[i] - y[i]));
            scale = std::max(scale, std::abs(y[i]));
        }
        return d / scale;
    };
    SparseSolver s;
    s.set_threads(2, 0);
    s.analyze(g.p);
    ASSERT_EQ(s.factor_threads(), 2) << s.ordering();
    std::vector<double> x_one, x, x_scaled;
    ASSERT_TRUE(s.factorize(g.values, {})); // allocates the factor, on one thread
    ASSERT_TRUE(s.solve(b, x_one));
    ASSERT_TRUE(s.factorize(g.values, {}));
    ASSERT_TRUE(s.solve(b, x));
    EXPECT_LT(differ(x, x_one), 1e-13);
    ASSERT_TRUE(s.factorize(scaled, shift));
    ASSERT_TRUE(s.solve(b, x_scaled));
    s.set_threads(1, 0);
    EXPECT_EQ(s.factor_threads(), 1);
    ASSERT_TRUE(s.factorize(scaled, shift));
    ASSERT_TRUE(s.solve(b, x));
    EXPECT_LT(differ(x_scaled, x), 1e-13);
    EXPECT_GT(differ(x_scaled, x_one), 1e-3);
    s.set_threads(2, 0);
    for (std::size_t u = 0; u < n; u += n / 9) {
        std::vector<double> negative(n, 0.0);
        negative[u] = -10;
        EXPECT_FALSE(s.factorize(g.values, negative)) << "unknown " << u;
        ASSERT_TRUE(s.factorize(g.values, {})) << "after unknown " << u;
        ASSERT_TRUE(s.solve(b, x));
        EXPECT_LT(differ(x, x_one), 1e-13) << "after unknown " << u;
    }
}

// The planar path's out-of-plane check uses the same test: in plane the column buckles in its
// plane, and that state is stable out of plane (a neutral rotation of the buckling plane).
TEST(SolverHonesty, PlanarColumnBucklesAndIsStableOutOfPlane) {
    for (int N : {353, 705}) {
        auto r = column(N, 1.01, "auto");
        ASSERT_TRUE(r.converged) << r.reason;
        EXPECT_EQ(r.model, "planar") << r.model_reason;
        double exact = elastica_tip(1.01, 20);
        EXPECT_NEAR(lateral_tip(r), exact, 0.02 * exact) << N;
    }
}

// A matrix with one tiny negative eigenvalue (-1e-12 of its scale) is indefinite; the same with
// an exact zero mode is semi-definite (neutral), and a definite one is definite.
TEST(SolverHonesty, StabilityTellsTinyNegativeFromNeutral) {
    // Tridiagonal chain [2 -1; -1 2 ...] plus a rank-one change of the last diagonal entry.
    const int n = 50;
    const SparsePattern p = chain_pattern(n);
    auto matrix = [&](double lowest) {
        // A = Q diag Q^T is awkward in sparse form; use the path Laplacian with free ends (one
        // zero mode: the constant vector) plus lowest * I / n shifted so the smallest
        // eigenvalue is exactly `lowest`.
        std::vector<double> v;
        for (int c = 0; c < n; ++c) {
            if (c > 0)
                v.push_back(-1);
            double deg = (c == 0 || c == n - 1) ? 1 : 2;
            v.push_back(deg + lowest);
        }
        return v;
    };
    std::vector<double> d(n, 1.0);
    SparseSolver chol;
    chol.analyze(p);
    Stability definite = assess_stability(chol, p, matrix(1e-3), d);
    EXPECT_TRUE(definite.stable);
    EXPECT_FALSE(definite.neutral);
    Stability neutral = assess_stability(chol, p, matrix(0), d);
    EXPECT_TRUE(neutral.stable) << neutral.describe();
    EXPECT_TRUE(neutral.neutral);
    EXPECT_LT(std::abs(neutral.lowest), 1e-14);
    for (double neg : {-1e-12, -1e-10, -1e-4}) {
        Stability st = assess_stability(chol, p, matrix(neg), d);
        EXPECT_FALSE(st.stable) << neg;
        EXPECT_NEAR(st.lowest, neg, 1e-3 * std::abs(neg) + 1e-15) << st.describe();
        // A verdict only (the out-of-plane checks): the same answer, the eigenvalue bounded.
        Stability v = assess_stability(chol, p, matrix(neg), d, 1e-14, StabilityDetail::Verdict);
        EXPECT_FALSE(v.stable) << neg;
        EXPECT_LE(v.lowest, -1e-14);
        EXPECT_TRUE(v.mode.empty());
    }
    for (double lowest : {1e-3, 0.0}) {
        Stability v = assess_stability(chol, p, matrix(lowest), d, 1e-14, StabilityDetail::Verdict);
        EXPECT_TRUE(v.stable) << lowest << ": " << v.describe();
    }
}

// A chain of nonlinear springs, E = sum 1/2 k d^2 + 1/4 d^4 over d = x[i+1] - x[i], pulled by
// forces b, and tied to the origin by 1/2 anchor x[0]^2 (anchor 0: a free chain, whose
// Hessian has the rigid shift as a neutral mode; k < 0: double wells, the Hessian indefinite
// near d = 0).
class SpringChain final : public Objective {
  public:
    SpringChain(int n, double anchor, double k = 1)
        : m_x(n, 0.0), m_b(n), m_anchor(anchor), m_k(k), m_p(chain_pattern(n)) {
        for (int i = 0; i < n; ++i)
            m_b[i] = std::sin(1.0 + i); // sums to ~0: the free chain still has a minimum
        double mean = 0;
        for (double v : m_b)
            mean += v / n;
        for (double& v : m_b)
            v -= mean;
    }
    std::size_t size() const override { return m_x.size(); }
    void get(std::vector<double>& x) const override { x = m_x; }
    void set(const std::vector<double>& x) override { m_x = x; }
    double value() const override { return energy(m_x); }
    double value_at(const std::vector<double>& x) override { return energy(x); }
    void derivatives(std::vector<double>& g, std::vector<double>& h) override {
        const std::size_t n = m_x.size();
        g.assign(n, 0.0);
        h.assign(m_p.row.size(), 0.0);
        for (std::size_t i = 0; i < n; ++i)
            g[i] = -m_b[i];
        g[0] += m_anchor * m_x[0];
        h[0] += m_anchor;
        for (std::size_t i = 0; i + 1 < n; ++i) {
            const double d = m_x[i + 1] - m_x[i], f = m_k * d + d * d * d, k = m_k + 3 * d * d;
            g[i] -= f;
            g[i + 1] += f;
            // Column c's entries: (c-1, c) at col_start[c], (c, c) after it.
            h[m_p.col_start[i + 1] - 1] += k; // (i, i)
            h[m_p.col_start[i + 1]] -= k;     // (i, i + 1)
            h[m_p.col_start[i + 1] + 1] += k; // (i + 1, i + 1)
        }
    }
    const SparsePattern& pattern() const override { return m_p; }
    void scale(std::vector<double>& d) const override { d.assign(m_x.size(), 1.0); }
    double residual(const std::vector<double>& g) const override {
        double r = 0;
        for (double v : g)
            r = std::max(r, std::abs(v));
        return r;
    }
    void perturb(double amplitude, unsigned seed) override {
        for (std::size_t i = 0; i < m_x.size(); ++i)
            m_x[i] += amplitude * std::sin(seed + 3.0 * static_cast<double>(i));
    }

  private:
    double energy(const std::vector<double>& x) const {
        double e = 0.5 * m_anchor * x[0] * x[0];
        for (std::size_t i = 0; i < x.size(); ++i)
            e -= m_b[i] * x[i];
        for (std::size_t i = 0; i + 1 < x.size(); ++i) {
            const double d = x[i + 1] - x[i];
            e += 0.5 * m_k * d * d + 0.25 * d * d * d * d;
        }
        return e;
    }
    std::vector<double> m_x, m_b;
    double m_anchor, m_k;
    SparsePattern m_p;
};

// A load step's tangent reuses the factorisation that proved the last state a minimum: its
// solve equals a fresh factorisation's, and it is refused wherever that factor is not H at
// the state in hand (the state moved, another factorisation came between, or the minimum was
// only semi-definite, whose factor is shifted).
TEST(SolverHonesty, TheFactorAtTheSolutionIsUsedOnlyWhereItIsThatHessian) {
    const int n = 40;
    SpringChain chain(n, 1.0);
    NewtonSolver solver;
    NewtonReport rep = solver.solve(chain);
    ASSERT_TRUE(rep.converged) << rep.reason;
    std::vector<double> g, h, b(n), x, fresh;
    chain.derivatives(g, h);
    for (int i = 0; i < n; ++i)
        b[i] = std::cos(0.3 * i);
    ASSERT_TRUE(solver.solve_at_solution(chain, b, x));
    SparseSolver chol;
    chol.analyze(chain.pattern());
    ASSERT_TRUE(chol.factorize(h, {}));
    ASSERT_TRUE(chol.solve(b, fresh));
    for (int i = 0; i < n; ++i)
        EXPECT_NEAR(x[i], fresh[i], 1e-12 * (1 + std::abs(fresh[i]))) << i;

    std::vector<double> state;
    chain.get(state);
    std::vector<double> moved = state;
    moved[n / 2] += 1e-12;
    chain.set(moved);
    EXPECT_FALSE(solver.solve_at_solution(chain, b, x)) << "the state moved";
    chain.set(state);
    EXPECT_TRUE(solver.solve_at_solution(chain, b, x)) << "back at the solution";
    std::vector<double> h2 = h;
    for (int c = 0; c < n; ++c)
        h2[chain.pattern().col_start[c + 1] - 1] *= 2; // the diagonal
    ASSERT_TRUE(solver.solve_linear(chain, LinearSolverKind::CholmodSimplicial, h2, b, x));
    EXPECT_FALSE(solver.solve_at_solution(chain, b, x)) << "another factorisation came between";

    SpringChain free_chain(n, 0.0);
    NewtonSolver free_solver;
    NewtonReport free_rep = free_solver.solve(free_chain);
    ASSERT_TRUE(free_rep.converged) << free_rep.reason;
    EXPECT_NE(free_rep.stability.find("semi-definite"), std::string::npos) << free_rep.stability;
    EXPECT_FALSE(free_solver.solve_at_solution(free_chain, b, x)) << "a shifted factor";
}

// A known saddle (NewtonOptions::saddle: a mode and a shift found on a smaller matrix) is
// checked, not trusted: at a minimum, whose Hessian factorises, Newton converges where it
// stands and takes no negative-curvature step along the hint; a hint of the wrong size is
// ignored.
TEST(SolverHonesty, AKnownSaddleIsCheckedNotTrusted) {
    const int n = 40;
    SpringChain chain(n, 1.0);
    ASSERT_TRUE(solve_equilibrium(chain).converged);
    std::vector<double> minimum;
    chain.get(minimum);
    Stability hint;
    hint.lowest = -1;
    hint.shift = 10;
    hint.mode.assign(n, 0.0);
    hint.mode[n / 2] = 1;
    for (std::size_t size : {std::size_t(n), std::size_t(n + 1)}) {
        hint.mode.resize(size, 0.0);
        NewtonOptions o;
        o.saddle = &hint;
        chain.set(minimum);
        NewtonSolver solver;
        NewtonReport rep = solver.solve(chain, o);
        ASSERT_TRUE(rep.converged) << rep.reason;
        EXPECT_EQ(rep.perturbations, 0) << size;
        EXPECT_EQ(rep.iterations, 0) << size;
        std::vector<double> x;
        chain.get(x);
        EXPECT_EQ(x, minimum) << size;
    }
}

// It always stops: a strand pinned at a single node and pushed along its axis (the straight
// state is a maximum along the free rotation) ends with a report, in bounded work, also with a
// small iteration limit and one step.
TEST(SolverHonesty, PinnedStrandPushedAxiallyStops) {
    const char* json = R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "s",
      "interpolation": "polyline", "points": [[0, 0], [20, 0]]}],
      "simulation": {"fix": [{"at_mm": [0, 0]}],
        "axial_forces": [{"strand": "s", "end": "end", "force_N": -0.001, "guided": false}]}})";
    auto d = design::parse_design(json, "pin.json");
    auto g = design::build_strand_graph(d);
    for (int iters : {20, 300}) {
        SimulationOptions o;
        o.newton.max_iterations = iters;
        o.max_total_iterations = 4000;
        auto r = simulate(g, *d.simulation, SEC, o);
        EXPECT_LE(r.iterations, 4000 + 1);
        if (!r.converged) {
            EXPECT_FALSE(r.reason.empty());
        }
    }
    // The budget is honoured to the iteration and named in the reason.
    SimulationOptions o;
    o.max_total_iterations = 50;
    auto r = simulate(g, *d.simulation, SEC, o);
    EXPECT_FALSE(r.converged);
    EXPECT_LE(r.iterations, 50);
    EXPECT_NE(r.reason.find("budget"), std::string::npos) << r.reason;
}

// A wall-clock budget stops a run that would otherwise go on.
TEST(SolverHonesty, TimeBudgetStopsTheRun) {
    SimulationOptions o;
    o.time_budget_s = 1e-9;
    const char* json = R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "s",
      "interpolation": "polyline", "points": [[0, 0], [20, 0]]}],
      "simulation": {"fix": [{"at_mm": [0, 0]}], "steps": 3,
        "forces": [{"at_mm": [20, 0], "force_N": [0, 0.001]}]}})";
    auto d = design::parse_design(json, "beam.json");
    auto g = design::build_strand_graph(d);
    auto r = simulate(g, *d.simulation, SEC, o);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("time budget"), std::string::npos) << r.reason;
}

} // namespace
} // namespace pdw::sim

namespace pdw::sim {
namespace {

// The rest shape's corner rounding scales with the strand width, as printed (it was 0.5 mm
// whatever the width): the closest approach of the rest curve to a right-angle polyline corner
// is proportional to the width (the fillet's tangent points at r from the corner, the spline
// through them r / (2 sqrt 2) from it).
TEST(SolverHonesty, CornerFilletFollowsTheStrandWidth) {
    auto g = test::graph_of(R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "l",
      "interpolation": "polyline", "points": [[0, 0], [10, 0], [10, 10]]}]})");
    for (double w : {0.4, 0.5, 1.0}) {
        Section sec;
        sec.width_mm = w;
        sec.height_mm = w;
        auto net = build_patch_model(g, sec);
        double best = 1e9;
        for (int k = 0; k <= 20000; ++k) {
            Vec3 p = net->rest_point(0, 20.0 * k / 20000);
            best = std::min(best, std::hypot(p.x - 10, p.y));
        }
        EXPECT_NEAR(best / w, 1 / (2 * std::sqrt(2.0)), 0.01) << "strand width " << w;
    }
}

} // namespace
} // namespace pdw::sim

namespace pdw::sim {
namespace {

// The default discretisation comes from the geometry (8 edges on a typical link between
// crossings, 40 on a strand that crosses nothing) and the summary says what was chosen.
TEST(SolverHonesty, DefaultResolutionFollowsTheGeometry) {
    auto grid = test::graph_of(test::mixed_grid_json(4, 4));
    EXPECT_NEAR(auto_edge_length(grid), 0.5, 1e-12);
    auto fine = test::graph_of(test::mixed_grid_json(4, 2));
    EXPECT_NEAR(auto_edge_length(fine), 0.25, 1e-12);
    auto lone = test::graph_of(R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "c",
      "interpolation": "polyline", "points": [[0, 0], [20, 0]]}]})");
    EXPECT_NEAR(auto_edge_length(lone), 0.5, 1e-12);
}

// Refinement converges: a 20 mm cantilever at 2000 and 4000 edges (tolerances that scale with
// round-off, not an absolute one below it) agrees to 1e-6 and with PL^3/3EI to 1e-5.
TEST(SolverHonesty, RefinementConvergesAt4000Edges) {
    const double L = 20, P = 1e-4;
    auto tip_at = [&](int N) {
        char buf[1024];
        std::snprintf(buf, sizeof buf, R"({"pdwcam": 1, "patterns": [{"type": "curve", "id": "b",
          "interpolation": "polyline", "points": [[-0.5, 0], [20, 0]]}],
          "simulation": {"max_edge_mm": %.17g, "steps": 1, "model": "planar",
            "fix": [{"region": {"min_mm": [-1, -1], "max_mm": [0, 1]}}],
            "forces": [{"at_mm": [20, 0], "force_N": [0, %.17g]}]}})",
                      L / N * 1.000001, P);
        auto d = design::parse_design(buf, "fine.json");
        auto g = design::build_strand_graph(d);
        auto r = simulate(g, *d.simulation, SEC);
        EXPECT_TRUE(r.converged) << N << " edges: " << r.reason;
        return r.network->vertex_position(r.network->rods()[0].v.back()).y;
    };
    const double exact = P * L * L * L / (3 * EI);
    const double t2 = tip_at(2000), t4 = tip_at(4000);
    EXPECT_NEAR(t4, t2, 1e-6 * exact);
    EXPECT_NEAR(t4, exact, 1e-5 * exact);
}

} // namespace
// Where the Hessian is indefinite, the search for the lowest shift that factorises starts from
// the rung the load path last needed (NewtonOptions::regularisation_memory): the same rung
// whatever it starts from, above it, below it or at it, so the same steps and the same state
// bit for bit, in fewer factorisations where the rung is the one remembered.
TEST(SolverHonesty, RememberedShiftFindsTheSameShiftInFewerFactorisations) {
    const int n = 30;
    auto run = [&](int remembered, int* left) {
        SpringChain chain(n, 1.0, -1.0); // double wells: indefinite at the straight start
        NewtonSolver solver;
        NewtonOptions o;
        int memory = remembered;
        o.regularisation_memory = &memory;
        NewtonReport rep = solver.solve(chain, o);
        EXPECT_TRUE(rep.converged) << rep.reason;
        std::vector<double> x;
        chain.get(x);
        if (left)
            *left = memory;
        return std::pair{rep, x};
    };
    int found = -1;
    const auto [fresh, x_fresh] = run(-1, &found);
    ASSERT_GT(fresh.regularized_steps, 0);
    ASSERT_GT(found, 2) << "the first shift needed is above the ladder's bottom rungs";
    const auto [again, x_again] = run(found, nullptr);
    EXPECT_EQ(again.iterations, fresh.iterations);
    EXPECT_EQ(again.residual_history, fresh.residual_history);
    EXPECT_EQ(x_again, x_fresh);
    EXPECT_LT(again.factorizations, fresh.factorizations);
    for (int start : {0, 1, found - 2, found + 1, found + 3, 16}) {
        const auto [r, x] = run(start, nullptr);
        EXPECT_EQ(r.residual_history, fresh.residual_history) << "from rung " << start;
        EXPECT_EQ(x, x_fresh) << "from rung " << start;
    }
}

} // namespace pdw::sim

// Our supernodal factorisation (sim/supernodal.hpp) against CHOLMOD's simplicial one, an
// independent implementation, on the shapes it meets: supernodes of one column to dense blocks
// of several panels, updates that land in consecutive rows of their target and updates that
// are scattered, one thread and two, the AVX2 kernel and the portable one. Not physics: it
// runs under the sanitizers too.
#include "sim/linear_solver.hpp"
#include "sim/supernodal.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace pdw::sim {
namespace {

struct Matrix {
    std::string name;
    SparsePattern p;
    std::vector<double> values;
};

struct Random {
    unsigned seed;
    double operator()() { // in [0, 1)
        seed = seed * 1664525u + 1013904223u;
        return ((seed >> 8) & 0xffffff) / 16777216.0;
    }
};

// A symmetric matrix from its upper entries, made strictly diagonally dominant (so positive
// definite), its unknowns numbered at random so that the fill-reducing order is far from the
// identity.
Matrix assemble(std::string name, int n, const std::map<std::pair<int, int>, double>& upper,
                Random& rnd) {
    std::vector<int> label(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
        label[static_cast<std::size_t>(i)] = i;
    for (int i = n - 1; i > 0; --i)
        std::swap(label[static_cast<std::size_t>(i)],
                  label[static_cast<std::size_t>(rnd() * (i + 1))]);
    std::vector<double> diag(static_cast<std::size_t>(n), 0.1);
    std::vector<std::vector<std::pair<int, double>>> cols(static_cast<std::size_t>(n));
    for (const auto& [rc, v] : upper) {
        const int a = label[static_cast<std::size_t>(rc.first)];
        const int b = label[static_cast<std::size_t>(rc.second)];
        cols[static_cast<std::size_t>(std::max(a, b))].push_back({std::min(a, b), v});
        diag[static_cast<std::size_t>(a)] += std::abs(v);
        diag[static_cast<std::size_t>(b)] += std::abs(v);
    }
    Matrix m{std::move(name), {}, {}};
    m.p.n = static_cast<std::size_t>(n);
    m.p.col_start.push_back(0);
    for (int c = 0; c < n; ++c) {
        auto& col = cols[static_cast<std::size_t>(c)];
        col.push_back({c, diag[static_cast<std::size_t>(c)]});
        std::sort(col.begin(), col.end());
        for (auto [r, v] : col) {
            m.p.row.push_back(r);
            m.values.push_back(v);
        }
        m.p.col_start.push_back(static_cast<int>(m.p.row.size()));
    }
    return m;
}

// side x side nodes of d unknowns each, every node coupled (a dense d x d block) to its eight
// neighbours, as a rod network's stencils couple a node to the next ones: the separators of a
// nested dissection are dense blocks of tens to a hundred columns. Couplings of either sign,
// or (attractive) all negative, an M-matrix: its lowest mode smooth over the whole grid.
Matrix block_grid(int side, int d, Random& rnd, bool attractive = false) {
    std::map<std::pair<int, int>, double> upper;
    auto node = [&](int x, int y) { return (y * side + x) * d; };
    auto couple = [&](int a, int b) {
        for (int i = 0; i < d; ++i)
            for (int j = 0; j < d; ++j) {
                const int r = a + i, c = b + j;
                if (r != c)
                    upper[{std::min(r, c), std::max(r, c)}] =
                        attractive ? -0.5 * rnd() : rnd() - 0.5;
            }
    };
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            couple(node(x, y), node(x, y));
            for (auto [dx, dy] : {std::pair{1, 0}, {0, 1}, {1, 1}, {-1, 1}}) {
                const int X = x + dx, Y = y + dy;
                if (X >= 0 && X < side && Y < side)
                    couple(node(x, y), node(X, Y));
            }
        }
    return assemble("block grid " + std::to_string(side), side * side * d, upper, rnd);
}

// A scalar grid Laplacian: supernodes of a few columns, updates scattered in their targets.
Matrix scalar_grid(int side, Random& rnd) {
    std::map<std::pair<int, int>, double> upper;
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            const int i = y * side + x;
            if (x + 1 < side)
                upper[{i, i + 1}] = -(0.5 + rnd());
            if (y + 1 < side)
                upper[{i, i + side}] = -(0.5 + rnd());
        }
    return assemble("scalar grid " + std::to_string(side), side * side, upper, rnd);
}

Matrix dense(int n, Random& rnd) {
    std::map<std::pair<int, int>, double> upper;
    for (int c = 0; c < n; ++c)
        for (int r = 0; r < c; ++r)
            upper[{r, c}] = rnd() - 0.5;
    return assemble("dense " + std::to_string(n), n, upper, rnd);
}

Matrix chain(int n, Random& rnd) {
    std::map<std::pair<int, int>, double> upper;
    for (int i = 0; i + 1 < n; ++i)
        upper[{i, i + 1}] = rnd() - 0.5;
    return assemble("chain " + std::to_string(n), n, upper, rnd);
}

std::vector<Matrix> matrices() {
    Random rnd{2024u};
    return {block_grid(24, 4, rnd), scalar_grid(60, rnd), dense(150, rnd),
            chain(300, rnd),        chain(1, rnd),        dense(2, rnd)};
}

double relative_difference(const std::vector<double>& x, const std::vector<double>& y) {
    double d = 0, scale = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        d = std::max(d, std::abs(x[i] - y[i]));
        scale = std::max(scale, std::abs(y[i]));
    }
    return d / scale;
}

// The right-hand side, and a shift that changes every pivot.
std::vector<double> rhs(std::size_t n) {
    std::vector<double> b(n);
    for (std::size_t i = 0; i < n; ++i)
        b[i] = std::cos(0.37 * static_cast<double>(i)) + 0.1;
    return b;
}

// CHOLMOD's simplicial factorisation on one thread: the reference.
std::vector<double> reference_solution(const Matrix& m, const std::vector<double>& shift) {
    SparseSolver s;
    s.set_threads(1);
    s.set_own_supernodal(std::numeric_limits<double>::infinity());
    s.analyze(m.p);
    EXPECT_TRUE(s.factorize(m.values, shift)) << m.name;
    std::vector<double> x;
    EXPECT_TRUE(s.solve(rhs(m.p.n), x));
    return x;
}

struct KernelGuard { // the AVX2 kernel back (where the machine has it) however a test ends
    ~KernelGuard() { detail::SupernodalCholesky::use_generic_kernel(false); }
};

TEST(Supernodal, SolvesAsCholmodSimplicialOnOneAndTwoThreadsWithEitherKernel) {
    KernelGuard guard;
    for (const Matrix& m : matrices()) {
        std::vector<double> shift(m.p.n);
        for (std::size_t i = 0; i < m.p.n; ++i)
            shift[i] = 0.05 * static_cast<double>(1 + i % 7);
        const std::vector<double> x_ref = reference_solution(m, {});
        const std::vector<double> x_ref_shift = reference_solution(m, shift);
        for (bool generic : {false, true}) {
            detail::SupernodalCholesky::use_generic_kernel(generic);
            for (int threads : {1, 2}) {
                const std::string what = m.name + ", " + std::to_string(threads) + " thread(s), " +
                                         detail::SupernodalCholesky::kernel_name();
                SparseSolver s;
                s.set_threads(threads, 0);
                s.set_own_supernodal(0);
                s.analyze(m.p);
                if (threads == 2 && m.p.n > 1000) {
                    EXPECT_EQ(s.factor_threads(), 2) << what;
                }
                std::vector<double> x;
                for (int repeat = 0; repeat < 2; ++repeat) { // the factor's space reused
                    ASSERT_TRUE(s.factorize(m.values, {})) << what;
                    ASSERT_TRUE(s.solve(rhs(m.p.n), x)) << what;
                    EXPECT_LT(relative_difference(x, x_ref), 1e-11) << what;
                    ASSERT_TRUE(s.factorize(m.values, shift)) << what;
                    ASSERT_TRUE(s.solve(rhs(m.p.n), x)) << what;
                    EXPECT_LT(relative_difference(x, x_ref_shift), 1e-11) << what;
                    EXPECT_GT(relative_difference(x_ref_shift, x_ref), 1e-3) << what;
                }
                if (threads == 2) { // one thread after all, on the two threads' analysis
                    s.set_threads(1, 0);
                    EXPECT_EQ(s.factor_threads(), 1) << what;
                    ASSERT_TRUE(s.factorize(m.values, {})) << what;
                    ASSERT_TRUE(s.solve(rhs(m.p.n), x)) << what;
                    EXPECT_LT(relative_difference(x, x_ref), 1e-11) << what;
                }
            }
        }
    }
}

// A matrix made indefinite at any unknown (early in the order, in either thread's half, or in
// the supernodes above them) is refused, as is one with a value that is not a number; the next
// factorisation of a definite matrix is whole again.
TEST(Supernodal, RefusesIndefiniteAndNotANumberAndRecovers) {
    for (const Matrix& m : matrices()) {
        if (m.p.n < 100)
            continue;
        const std::vector<double> x_ref = reference_solution(m, {});
        for (int threads : {1, 2}) {
            SparseSolver s;
            s.set_threads(threads, 0);
            s.set_own_supernodal(0);
            s.analyze(m.p);
            std::vector<double> x;
            for (std::size_t u = 0; u < m.p.n; u += m.p.n / 11) {
                const std::string what = m.name + ", " + std::to_string(threads) +
                                         " thread(s), unknown " + std::to_string(u);
                std::vector<double> negative(m.p.n, 0.0);
                negative[u] = -1e3;
                EXPECT_FALSE(s.factorize(m.values, negative)) << what;
                std::vector<double> nan_values = m.values;
                // A diagonal entry, and the first entry of a column (off the diagonal where
                // the column has one).
                nan_values[static_cast<std::size_t>(m.p.col_start[u + 1] - 1)] =
                    std::numeric_limits<double>::quiet_NaN();
                EXPECT_FALSE(s.factorize(nan_values, {})) << what << ", NaN on the diagonal";
                nan_values = m.values;
                nan_values[static_cast<std::size_t>(m.p.col_start[u])] =
                    std::numeric_limits<double>::quiet_NaN();
                EXPECT_FALSE(s.factorize(nan_values, {})) << what << ", NaN";
                ASSERT_TRUE(s.factorize(m.values, {})) << what;
                ASSERT_TRUE(s.solve(rhs(m.p.n), x)) << what;
                EXPECT_LT(relative_difference(x, x_ref), 1e-11) << what;
            }
        }
    }
}

// Shifted just past its lowest eigenvalue (found by bisection with CHOLMOD's simplicial
// factorisation), an M-matrix is indefinite through its smooth lowest mode, whose pivot fails
// last: in the supernodes above the bins (every principal submatrix's lowest eigenvalue is
// higher), the largest of them factorised by both threads. Ours
// refuses it on either thread count, and accepts the matrix shifted just short of it.
TEST(Supernodal, RefusesJustPastTheLowestEigenvalue) {
    Random rnd{99u};
    const Matrix m = block_grid(36, 4, rnd, true);
    SparseSolver ref;
    ref.set_threads(1);
    ref.set_own_supernodal(std::numeric_limits<double>::infinity());
    ref.analyze(m.p);
    auto definite = [&](SparseSolver& s, double sigma) {
        return s.factorize(m.values, std::vector<double>(m.p.n, -sigma));
    };
    double lo = 0, hi = 1;
    while (definite(ref, hi))
        hi *= 2;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (definite(ref, mid) ? lo : hi) = mid;
    }
    ASSERT_GT(lo, 0);
    for (int threads : {1, 2}) {
        SparseSolver s;
        s.set_threads(threads, 0);
        s.set_own_supernodal(0);
        s.analyze(m.p);
        EXPECT_EQ(s.factor_threads(), threads);
        EXPECT_FALSE(definite(s, hi * (1 + 1e-6))) << threads << " thread(s), lowest " << lo;
        EXPECT_TRUE(definite(s, lo * (1 - 1e-6))) << threads << " thread(s), lowest " << lo;
    }
}

// The nested dissection started on a second thread beside AMD's ordering (from 2 x 10^4
// unknowns, on two threads) gives the analysis it gives one after the other: the same
// ordering, factor and solution bit for bit, every time (METIS, whose random state the threads
// share, never runs on both at once).
TEST(Supernodal, ConcurrentAnalysisIsTheSequentialOne) {
    Random rnd{77u};
    const Matrix m = block_grid(72, 4, rnd); // 20 736 unknowns
    ASSERT_GE(m.p.n, 20000u);
    auto analysed = [&](bool concurrent, std::string& ordering, double& lnz, double& fl) {
        SparseSolver s;
        s.set_threads(2);
        s.set_concurrent_analysis(concurrent);
        s.analyze(m.p);
        ordering = s.ordering();
        lnz = s.factor_nonzeros();
        fl = s.factor_flops();
        EXPECT_TRUE(s.factorize(m.values, {}));
        std::vector<double> x;
        EXPECT_TRUE(s.solve(rhs(m.p.n), x));
        return x;
    };
    std::string o0, o1, o2;
    double lnz0, lnz1, lnz2, fl0, fl1, fl2;
    const auto x0 = analysed(false, o0, lnz0, fl0);
    const auto x1 = analysed(true, o1, lnz1, fl1);
    const auto x2 = analysed(true, o2, lnz2, fl2);
    EXPECT_NE(o0.find("nested dissection"), std::string::npos) << o0;
    EXPECT_EQ(o1, o0);
    EXPECT_EQ(lnz1, lnz0);
    EXPECT_EQ(fl1, fl0);
    EXPECT_EQ(x1, x0);
    EXPECT_EQ(o2, o0);
    EXPECT_EQ(lnz2, lnz0);
    EXPECT_EQ(x2, x0);
    EXPECT_LT(relative_difference(x0, reference_solution(m, {})), 1e-12);
}

} // namespace
} // namespace pdw::sim

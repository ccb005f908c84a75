#include "sim/linear_solver.hpp"

#include "sim/supernodal.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <bit>
#include <cholmod.h>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>
#include <thread>
#include <utility>

namespace pdw::sim {

namespace {
using EigenMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using EigenVector = Eigen::VectorXd;

struct KindName {
    LinearSolverKind kind;
    const char* name;
};
constexpr KindName KIND_NAMES[] = {
    {LinearSolverKind::CholmodSimplicial, "cholmod"},
    {LinearSolverKind::CholmodSimplicialOnly, "cholmod-simplicial"},
    {LinearSolverKind::CholmodSupernodal, "cholmod-supernodal"},
    {LinearSolverKind::EigenLdlt, "eigen-ldlt"},
    {LinearSolverKind::ConjugateGradient, "cg"},
};
bool is_simplicial(LinearSolverKind k) {
    return k == LinearSolverKind::CholmodSimplicial || k == LinearSolverKind::CholmodSimplicialOnly;
}
bool is_cholmod(LinearSolverKind k) {
    return is_simplicial(k) || k == LinearSolverKind::CholmodSupernodal;
}
} // namespace

const char* linear_solver_name(LinearSolverKind kind) {
    for (const auto& k : KIND_NAMES)
        if (k.kind == kind)
            return k.name;
    return "?";
}

bool parse_linear_solver(const std::string& name, LinearSolverKind& kind) {
    for (const auto& k : KIND_NAMES)
        if (name == k.name) {
            kind = k.kind;
            return true;
        }
    return false;
}

bool is_direct(LinearSolverKind kind) {
    return kind != LinearSolverKind::ConjugateGradient;
}

namespace {

// Flops per factorisation from which the simplicial kind factorises by our supernodal
// factorisation instead (docs/simulation.md, "The solver"): ours is faster at every size
// measured (0.06 against 0.16 ms at 990 DoFs), but below ~3 ms of CHOLMOD's work the time is
// not worth a different round-off, and CHOLMOD's simplicial order of operations, on the
// small matrices the tests build, finds exact zero pivots that ours rounds to tiny positive
// ones (a free chain's rigid mode).
constexpr double DEFAULT_OWN_SUPERNODAL_FLOPS = 1e7;

// Most rows above the bins done as a dense Schur complement (s^2 doubles per thread).
constexpr std::size_t MAX_SCHUR_ROWS = 2000;

// Rows of a simplicial factor that two threads can factorise at once. cholmod_rowfac computes
// L one row at a time, row k from the rows of its descendants in the elimination tree, so the
// rows of disjoint subtrees are independent and can be computed in parallel, each into its own
// columns, and the rows above them afterwards. The plan: subtrees in two bins of about equal
// work, and the remaining rows (their ancestors, the top separator's) in increasing order.
struct RowSplit {
    std::vector<std::pair<int, int>> bins[2]; ///< row ranges [begin, end) per thread
    std::vector<std::pair<int, int>> top;     ///< the rest, after both
    double parallel_time = 1;                 ///< estimated time against one thread's
    std::vector<int> parent;                  ///< the elimination tree
    std::vector<signed char> owner;           ///< per row: its bin, or 2 for the rows above
    std::vector<int> top_rows, top_index;     ///< the rows above in order; a row's place or -1
};

// The plan from the factor's elimination tree (parent, -1 at a root) and each row's cost: the
// heaviest subtree split into its children, step by step, and the split with the lowest
// estimate (the rows above the bins plus the heavier bin) kept. Empty where the tree is not
// postordered (a subtree's rows not contiguous) or nothing splits.
RowSplit plan_row_split(const std::vector<int>& parent, const std::vector<double>& w) {
    RowSplit plan;
    const int n = static_cast<int>(parent.size());
    std::vector<double> W(static_cast<std::size_t>(n));
    std::vector<int> size(static_cast<std::size_t>(n), 1);
    std::vector<std::vector<int>> children(static_cast<std::size_t>(n));
    std::vector<int> roots;
    for (int i = 0; i < n; ++i) { // children before their parents
        const int p = parent[static_cast<std::size_t>(i)];
        W[static_cast<std::size_t>(i)] += w[static_cast<std::size_t>(i)];
        if (p < 0) {
            roots.push_back(i);
            continue;
        }
        if (p <= i || p >= n)
            return plan;
        W[static_cast<std::size_t>(p)] += W[static_cast<std::size_t>(i)];
        size[static_cast<std::size_t>(p)] += size[static_cast<std::size_t>(i)];
        children[static_cast<std::size_t>(p)].push_back(i);
    }
    auto first = [&](int j) { return j - size[static_cast<std::size_t>(j)] + 1; };
    for (int i = 0; i < n; ++i) { // postordered: every subtree within its parent's range
        const int p = parent[static_cast<std::size_t>(i)];
        if (p >= 0 && first(i) < first(p))
            return plan;
    }
    double total = 0;
    for (int r : roots)
        total += W[static_cast<std::size_t>(r)];
    // Largest-first into the lighter bin.
    auto assign = [&](std::vector<int> cand, std::vector<int>* bins, double& heavier) {
        std::sort(cand.begin(), cand.end(), [&](int a, int b) {
            return W[static_cast<std::size_t>(a)] > W[static_cast<std::size_t>(b)];
        });
        double load[2] = {0, 0};
        for (int j : cand) {
            const int b = load[1] < load[0] ? 1 : 0;
            load[b] += W[static_cast<std::size_t>(j)];
            bins[b].push_back(j);
        }
        heavier = std::max(load[0], load[1]);
    };
    std::vector<int> cand = roots, best;
    double top = 0, best_time = total;
    for (int step = 0; step < 4096 && !cand.empty() && top < 0.5 * total; ++step) {
        std::vector<int> bins[2];
        double heavier = 0;
        assign(cand, bins, heavier);
        if (top + heavier < best_time) {
            best_time = top + heavier;
            best = cand;
        }
        // Split the heaviest subtree: its root row joins the rows after the bins.
        auto h = std::max_element(cand.begin(), cand.end(), [&](int a, int b) {
            return W[static_cast<std::size_t>(a)] < W[static_cast<std::size_t>(b)];
        });
        const int j = *h;
        cand.erase(h);
        top += w[static_cast<std::size_t>(j)];
        for (int c : children[static_cast<std::size_t>(j)])
            cand.push_back(c);
    }
    if (best.empty())
        return plan;
    std::vector<int> bins[2];
    double heavier = 0;
    assign(best, bins, heavier);
    plan.owner.assign(static_cast<std::size_t>(n), 2);
    for (int b = 0; b < 2; ++b) {
        for (int j : bins[b]) {
            plan.bins[b].push_back({first(j), j + 1});
            std::fill(plan.owner.begin() + first(j), plan.owner.begin() + j + 1,
                      static_cast<signed char>(b));
        }
        std::sort(plan.bins[b].begin(), plan.bins[b].end());
    }
    for (int k = 0; k < n;) {
        if (plan.owner[static_cast<std::size_t>(k)] != 2) {
            ++k;
            continue;
        }
        int e = k;
        while (e < n && plan.owner[static_cast<std::size_t>(e)] == 2)
            ++e;
        plan.top.push_back({k, e});
        k = e;
    }
    plan.parent = parent;
    plan.top_index.assign(static_cast<std::size_t>(n), -1);
    for (const auto& [begin, end] : plan.top)
        for (int k = begin; k < end; ++k) {
            plan.top_index[static_cast<std::size_t>(k)] = static_cast<int>(plan.top_rows.size());
            plan.top_rows.push_back(k);
        }
    // With the rows above done as a Schur complement (factorize_two_threads), most of their
    // work, the updates from the bins' columns, runs in the bins' threads (taken as half each),
    // and what stays sequential is the dense factor of the complement (s^3 / 6 multiply-adds).
    const double s3 = std::pow(static_cast<double>(plan.top_rows.size()), 3) / 6;
    double top_work = 0;
    for (int k : plan.top_rows)
        top_work += w[static_cast<std::size_t>(k)];
    plan.parallel_time = plan.top_rows.size() <= MAX_SCHUR_ROWS
                             ? (heavier + 0.5 * std::max(0.0, top_work - s3) + s3) / total
                             : best_time / total;
    return plan;
}

} // namespace

struct SparseSolver::Impl {
    // CHOLMOD
    cholmod_common c{};
    cholmod_sparse* A = nullptr;
    cholmod_factor* L = nullptr;
    // Eigen (LDL^T and conjugate gradients): the matrix in the pattern's upper-triangular CSC.
    EigenMatrix M;
    Eigen::SimplicialLDLT<EigenMatrix, Eigen::Upper, Eigen::AMDOrdering<int>> ldlt;
    Eigen::IncompleteCholesky<double, Eigen::Upper, Eigen::AMDOrdering<int>> ic;
    bool eigen_analyzed = false;
    std::size_t n = 0;
    std::vector<int> diag; ///< slot of each diagonal entry
    // CHOLMOD factorises the matrix in its fill-reducing order. Handed the pattern's order it
    // would permute (and, simplicial, transpose twice) a fresh copy at every factorisation, a
    // quarter of a pull's time; instead A holds the permuted matrix, filled through `slot`, and
    // is analysed in its natural order. perm[i]: the pattern's row at permuted row i.
    std::vector<int> slot, perm;
    std::vector<double> pb; ///< a right-hand side in the permuted order
    // Two threads for the simplicial factorisation (plan_row_split), planned in the analysis;
    // each thread its own CHOLMOD workspace.
    int threads = 0;             ///< 0: as the machine has, at most 2
    double parallel_flops = 1e7; ///< from this many flops per factorisation (~3 ms)
    RowSplit split;              ///< empty: one thread
    double fl = 0, lnz = 0;      ///< the chosen analysis's flops and factor nonzeros
    cholmod_common cw[2]{};
    bool cw_started = false;
    // Our supernodal factorisation (supernodal.hpp) on CHOLMOD's supernodal analysis, for the
    // simplicial kind from `own_flops` flops per factorisation.
    double own_flops = DEFAULT_OWN_SUPERNODAL_FLOPS;
    bool concurrent_analysis = true; ///< set_concurrent_analysis
    detail::SupernodalCholesky own;
    bool use_own = false;
    int thread_count() const {
        return threads > 0 ? threads
                           : static_cast<int>(std::min(2u, std::thread::hardware_concurrency()));
    }
    /// A CHOLMOD workspace that prints nothing and factorises LL^T (fails on indefinite
    /// matrices).
    static void start(cholmod_common& common) {
        cholmod_start(&common);
        common.print = 0;
        common.error_handler = nullptr;
        common.final_ll = 1;
    }
    explicit Impl(LinearSolverKind kind) {
        start(c);
        // Supernodal runs dense BLAS on the supernodes: Debian's reference BLAS unless an
        // optimised one is installed (docs/simulation.md).
        c.supernodal =
            kind == LinearSolverKind::CholmodSupernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
        c.quick_return_if_not_posdef = 1;
    }
    ~Impl() {
        clear();
        cholmod_finish(&c);
        if (cw_started)
            for (auto& w : cw)
                cholmod_finish(&w);
    }
    void clear() {
        if (L)
            cholmod_free_factor(&L, &c);
        if (A)
            cholmod_free_sparse(&A, &c);
        eigen_analyzed = false;
        split = RowSplit{};
        use_own = false;
    }
    /// Whether to factorise on two threads: a plan, and the factor allocated (the first
    /// factorisation, by cholmod_factorize, allocates it; the rows' calls need its columns).
    bool use_two_threads() const {
        return thread_count() >= 2 && !split.bins[0].empty() && !split.bins[1].empty() && L &&
               !L->is_super && L->is_ll && L->xtype == CHOLMOD_REAL;
    }
    /// plan_row_split for the factor of the permuted matrix S (symmetric upper, analysed in its
    /// natural order) from its elimination tree and its rows' patterns (cholmod_row_subtree),
    /// without factorising: row k's cost is one step per entry L(k, i) for each earlier entry of
    /// column i (the up-looking solve) plus its own. Empty where it is not worth a thread (the
    /// estimate above 0.85 of one thread's time).
    RowSplit plan_for(cholmod_sparse* S) {
        const std::size_t nn = S->nrow;
        std::vector<int> parent(nn);
        std::vector<double> w(nn, 1.0);
        if (!cholmod_etree(S, parent.data(), &c))
            return {};
        cholmod_sparse* R = cholmod_allocate_sparse(nn, 1, nn, 0, 1, 0, CHOLMOD_PATTERN, &c);
        if (!R)
            return {};
        std::vector<int> earlier(nn, 0);
        const auto* Rp = static_cast<const int*>(R->p);
        const auto* Ri = static_cast<const int*>(R->i);
        for (std::size_t k = 0; k < nn; ++k) {
            if (!cholmod_row_subtree(S, nullptr, k, parent.data(), R, &c)) {
                cholmod_free_sparse(&R, &c);
                return {};
            }
            for (int t = 0; t < Rp[1]; ++t)
                w[k] += earlier[static_cast<std::size_t>(Ri[t])]++ + 1;
        }
        cholmod_free_sparse(&R, &c);
        RowSplit plan = plan_row_split(parent, w);
        return plan.parallel_time <= 0.85 ? plan : RowSplit{};
    }
    /// The permuted matrix's and the factor's arrays (upper CSC; L's columns, their ends and
    /// entry counts).
    struct Arrays {
        const int *Ap, *Ai;
        const double* Ax;
        const int *Lp, *Lnext;
        int* Li;
        double* Lx;
        int* Lnz;
    };
    Arrays arrays() const {
        return {static_cast<const int*>(A->p),    static_cast<const int*>(A->i),
                static_cast<const double*>(A->x), static_cast<const int*>(L->p),
                static_cast<const int*>(L->next), static_cast<int*>(L->i),
                static_cast<double*>(L->x),       static_cast<int*>(L->nz)};
    }
    /// Per thread: the up-looking solves' work vectors (interleaved: SCHUR_BLOCK entries per
    /// node, one per row of the block), the block's rows each node belongs to, and the bin's
    /// share of the Schur complement of the rows above (lower triangle, s x s) and of its
    /// diagonal.
    struct SchurWork {
        std::vector<double> W, T, S, d;
        std::vector<unsigned char> in_rows; ///< per node: a bit per row of the block
        std::vector<int> nodes;             ///< the block's row subtrees' nodes in the bin
        std::vector<int> bin_nz;            ///< per column: its entries from the bin's own rows
    };
    SchurWork sw[2];
    std::vector<double> schur; ///< the complement, then its dense factor
    /// Bin b's part of the rows above: for each such row k, the solve of row k of L over the
    /// bin's columns (as cholmod_rowfac's, restricted to the row subtree's nodes in the bin),
    /// its entries L(k, i) appended to those columns, and what they subtract from the row's
    /// entries in the rows above (S) and from its diagonal (d). The rows go SCHUR_BLOCK at a
    /// time: consecutive rows of the top separator share most of their subtrees, and one pass
    /// over a column of L serves the block's solves together, in vector operations (a pass
    /// per row, scalar, was a fifth of the 100 x 100 pull's samples; 4 rows took the
    /// 100 x 100 grid's two-thread factorisation 470-480 -> 420-433 ms, 8 and 6 rows less:
    /// their subtrees' union grows). The nodes go in increasing order, which is every row's
    /// order of descendants first (the tree is postordered). The bins' columns do not meet:
    /// the two run at once. False where a column would outgrow its space (not expected: the
    /// pattern is the analysis's).
    static constexpr int SCHUR_BLOCK = 4;
    static_assert(SCHUR_BLOCK <= 8, "a node's rows of the block are the bits of a byte");
    bool schur_part(int b) {
        constexpr int B = SCHUR_BLOCK;
        SchurWork& w = sw[b];
        const std::size_t ns = split.top_rows.size();
        const auto [Ap, Ai, Ax, Lp, Lnext, Li, Lx, Lnz] = arrays();
        const signed char* owner = split.owner.data();
        const int* parent = split.parent.data();
        const int* top_index = split.top_index.data();
        w.W.resize(n * B, 0.0);
        w.T.assign(ns * B, 0.0);
        w.S.assign(ns * ns, 0.0);
        w.d.assign(ns, 0.0);
        w.in_rows.resize(n, 0);
        // A bin column holds its bin's rows first, then the rows above as they are appended
        // here: its bin entries end at bin_nz (the rest are rows above, no owner test needed).
        w.bin_nz.assign(Lnz, Lnz + n);
        const int* bin_nz = w.bin_nz.data();
        double* W = w.W.data();
        double* T = w.T.data();
        unsigned char* in_rows = w.in_rows.data();
        for (std::size_t kt0 = 0; kt0 < ns; kt0 += B) {
            const int nb = static_cast<int>(std::min<std::size_t>(B, ns - kt0));
            // Scatter the bin's entries of column k of triu(A) for each row k of the block,
            // and gather the union of their row subtrees' nodes in the bin (a path up to a
            // node already the row's).
            w.nodes.clear();
            for (int j = 0; j < nb; ++j) {
                const int k = split.top_rows[kt0 + static_cast<std::size_t>(j)];
                const auto bit = static_cast<unsigned char>(1u << j);
                for (int p = Ap[k]; p < Ap[k + 1]; ++p) {
                    int i = Ai[p];
                    if (i > k)
                        break;
                    if (owner[i] != b)
                        continue;
                    W[static_cast<std::size_t>(i) * B + static_cast<std::size_t>(j)] = Ax[p];
                    for (; i >= 0 && owner[i] == b && !(in_rows[i] & bit); i = parent[i]) {
                        if (in_rows[i] == 0)
                            w.nodes.push_back(i);
                        in_rows[i] |= bit;
                    }
                }
            }
            std::sort(w.nodes.begin(), w.nodes.end());
            double Sb[B][B] = {}; // within the block: -sum_i L(k_j, i) L(k_m, i), m < j
            double dk[B] = {};
            using Rows = Eigen::Array<double, B, 1>; // one entry per row of the block
            using RowsAt = Eigen::Map<Rows>;
            for (const int i : w.nodes) {
                RowsAt Wi(W + static_cast<std::size_t>(i) * B);
                const Rows yv = Wi / Lx[Lp[i]]; // rows without node i: 0 throughout
                Wi.setZero();
                const double* y = yv.data();
                const int p0 = Lp[i], pbin = p0 + bin_nz[i];
                int pend = p0 + Lnz[i];
                const unsigned rows = in_rows[i];
                in_rows[i] = 0;
                // All the block's rows at once where most of them have the node, else only
                // those that do (the same operations on their entries either way).
                if (2 * std::popcount(rows) > B) {
                    for (int p = p0 + 1; p < pbin; ++p)
                        RowsAt(W + static_cast<std::size_t>(Li[p]) * B) -= Lx[p] * yv;
                    for (int p = pbin; p < pend; ++p)
                        RowsAt(T + static_cast<std::size_t>(top_index[Li[p]]) * B) -= Lx[p] * yv;
                } else {
                    for (int j = 0; j < nb; ++j) {
                        if (!(rows & (1u << j)))
                            continue;
                        const double yj = y[j];
                        for (int p = p0 + 1; p < pbin; ++p)
                            W[static_cast<std::size_t>(Li[p]) * B + static_cast<std::size_t>(j)] -=
                                Lx[p] * yj;
                        for (int p = pbin; p < pend; ++p)
                            T[static_cast<std::size_t>(top_index[Li[p]]) * B +
                              static_cast<std::size_t>(j)] -= Lx[p] * yj;
                    }
                }
                for (int j = 0; j < nb; ++j) {
                    if (!(rows & (1u << j)))
                        continue;
                    for (int m = 0; m < j; ++m)
                        Sb[j][m] -= y[j] * y[m];
                    dk[j] += y[j] * y[j];
                    if (pend >= Lp[Lnext[i]])
                        return false;
                    Li[pend] = split.top_rows[kt0 + static_cast<std::size_t>(j)];
                    Lx[pend] = y[j];
                    ++pend;
                    ++Lnz[i];
                }
            }
            for (int j = 0; j < nb; ++j) {
                const std::size_t kt = kt0 + static_cast<std::size_t>(j);
                double* row = w.S.data() + kt * ns;
                for (std::size_t lt = 0; lt < kt0; ++lt) {
                    row[lt] = T[lt * B + static_cast<std::size_t>(j)];
                    T[lt * B + static_cast<std::size_t>(j)] = 0;
                }
                for (int m = 0; m < j; ++m)
                    row[kt0 + static_cast<std::size_t>(m)] = Sb[j][m];
                w.d[kt] = dk[j];
            }
        }
        return true;
    }
    /// The rows above the bins from the two bins' parts: the complement M = A_tt - S_0 - S_1,
    /// factorised densely (row by row, as the up-looking solve does), its factor stored in
    /// the top columns of L (its exact zeros are the pattern's structural ones, left out).
    /// False where M is not positive definite (or a column would outgrow its space).
    bool schur_top() {
        const std::size_t ns = split.top_rows.size();
        const auto [Ap, Ai, Ax, Lp, Lnext, Li, Lx, Lnz] = arrays();
        schur.assign(ns * ns, 0.0);
        for (std::size_t kt = 0; kt < ns; ++kt) {
            const int k = split.top_rows[kt];
            double* row = schur.data() + kt * ns;
            for (int p = Ap[k]; p < Ap[k + 1]; ++p) {
                const int i = Ai[p];
                if (i > k)
                    break;
                const int it = split.top_index[static_cast<std::size_t>(i)];
                if (it >= 0)
                    row[it] += Ax[p];
            }
            const double* s0 = sw[0].S.data() + kt * ns;
            const double* s1 = sw[1].S.data() + kt * ns;
            for (std::size_t lt = 0; lt < kt; ++lt)
                row[lt] += s0[lt] + s1[lt];
            row[kt] -= sw[0].d[kt] + sw[1].d[kt];
            // Row kt of the factor: L(k, l) = (M(k, l) - L(k, :l) . L(l, :l)) / L(l, l).
            for (std::size_t lt = 0; lt < kt; ++lt) {
                const double* rl = schur.data() + lt * ns;
                double acc = row[lt];
                for (std::size_t m = 0; m < lt; ++m)
                    acc -= row[m] * rl[m];
                row[lt] = acc / rl[lt];
            }
            double dk = row[kt];
            for (std::size_t m = 0; m < kt; ++m)
                dk -= row[m] * row[m];
            if (!(dk > 0))
                return false;
            row[kt] = std::sqrt(dk);
        }
        for (std::size_t lt = 0; lt < ns; ++lt) {
            const int l = split.top_rows[lt];
            int p = Lp[l];
            Li[p] = l;
            Lx[p] = schur[lt * ns + lt];
            for (std::size_t kt = lt + 1; kt < ns; ++kt) {
                const double v = schur[kt * ns + lt];
                if (v == 0)
                    continue;
                if (++p >= Lp[Lnext[l]])
                    return false;
                Li[p] = split.top_rows[kt];
                Lx[p] = v;
            }
            Lnz[l] = p - Lp[l] + 1;
        }
        return true;
    }
    /// The factorisation by plan_row_split's rows: the two bins at once, each thread into its
    /// own copy of the factor's header (the arrays shared, their columns disjoint; a bin that
    /// is not positive definite sets only its copy's `minor`), then the rows above: as a
    /// Schur complement (schur_part in each bin's thread, then schur_top) where there are at
    /// most MAX_SCHUR_ROWS of them, else by cholmod_rowfac in order. The bins' rows are the
    /// one-thread factor's bit for bit; the rows above differ from it by round-off (their
    /// updates summed per bin).
    bool factorize_two_threads() {
        if (!cw_started) {
            for (auto& w : cw)
                start(w);
            cw_started = true;
        }
        double beta[2] = {0, 0};
        auto* Lnz = static_cast<int*>(L->nz);
        std::fill(Lnz, Lnz + n, 1); // every column empty but its diagonal: a fresh factorisation
        L->minor = n;
        cholmod_factor part[2] = {*L, *L};
        const bool by_schur = split.top_rows.size() <= MAX_SCHUR_ROWS;
        bool ok[2] = {true, true}, grown[2] = {false, false}; // per bin: its thread's own
        auto run = [&](int b) {
            for (const auto& [begin, end] : split.bins[b])
                if (!cholmod_rowfac(A, nullptr, beta, static_cast<std::size_t>(begin),
                                    static_cast<std::size_t>(end), &part[b], &cw[b]) ||
                    cw[b].status == CHOLMOD_NOT_POSDEF) {
                    ok[b] = false;
                    return;
                }
            if (by_schur && !schur_part(b))
                grown[b] = true;
        };
        std::thread second(run, 1);
        run(0);
        second.join();
        if (!ok[0] || !ok[1]) {
            L->minor = std::min(part[0].minor, part[1].minor);
            return false;
        }
        if (grown[0] || grown[1])
            throw std::runtime_error("CHOLMOD: a factor column outgrew its analysed pattern");
        if (by_schur) {
            if (!schur_top()) {
                L->minor = static_cast<std::size_t>(split.top_rows.front());
                return false;
            }
            return true;
        }
        for (const auto& [begin, end] : split.top)
            if (!cholmod_rowfac(A, nullptr, beta, static_cast<std::size_t>(begin),
                                static_cast<std::size_t>(end), L, &c) ||
                c.status == CHOLMOD_NOT_POSDEF)
                return false;
        return L->minor == n;
    }
    /// The values (plus the diagonal shift) into the matrix storage of the kind.
    void load(double* dst, const std::vector<double>& values, const std::vector<double>& shift) {
        std::memcpy(dst, values.data(), values.size() * sizeof(double));
        if (!shift.empty())
            for (std::size_t j = 0; j < n; ++j)
                dst[diag[j]] += shift[j];
    }
    /// CHOLMOD's copy: values through the slots, the shift on the permuted diagonal.
    void load_permuted(const std::vector<double>& values, const std::vector<double>& shift) {
        auto* x = static_cast<double*>(A->x);
        for (std::size_t k = 0; k < values.size(); ++k)
            x[slot[k]] = values[k];
        if (!shift.empty())
            for (std::size_t j = 0; j < n; ++j)
                x[slot[diag[j]]] += shift[j];
    }
    /// The symbolic analysis of the pattern `p` (upper CSC) for CHOLMOD: the fill-reducing
    /// ordering on the pattern itself, then the matrix stored permuted (upper for the
    /// simplicial kind, lower for the supernodal one: the layouts each factorises without a
    /// copy) and analysed again in its natural order, which keeps the ordering's fill.
    /// The ordering: AMD, and from 3000 DoFs, where AMD's factor is dense, also METIS,
    /// whichever factorises in fewer flops (neither wins everywhere: on open grid patches AMD
    /// takes 10-30 % fewer and its analysis a quarter of the time, on periodic sliding
    /// supercells METIS 10x fewer). With two threads (simplicial, from `parallel_flops`): the
    /// plan for that ordering, and CHOLMOD's nested dissection with its plan, the one with the
    /// lower flops x planned share kept. Returns the one used.
    int analyze_cholmod(const SparsePattern& p, bool supernodal);
    /// On L, A's supernodal symbolic factor: its values allocated, and our factorisation
    /// prepared on it, on two threads where plan_row_split finds two halves of its assembly
    /// tree worth them.
    void own_supernodal() {
        if (!L->is_super)
            throw std::runtime_error("CHOLMOD: supernodal symbolic analysis failed");
        if (!cholmod_change_factor(CHOLMOD_REAL, 1, 1, 1, 1, L, &c) || !L->x)
            throw std::runtime_error("CHOLMOD: out of memory allocating the factor");
        detail::SupernodalLayout layout;
        layout.n = static_cast<int>(n);
        layout.nsuper = static_cast<int>(L->nsuper);
        layout.super = static_cast<const int*>(L->super);
        layout.pi = static_cast<const int*>(L->pi);
        layout.px = static_cast<const int*>(L->px);
        layout.rows = static_cast<const int*>(L->s);
        // The values straight from the pattern's order: A's entry slot[k] is pattern slot k.
        std::vector<int> value_index(slot.size());
        for (std::size_t k = 0; k < slot.size(); ++k)
            value_index[static_cast<std::size_t>(slot[k])] = static_cast<int>(k);
        if (!own.prepare(layout, static_cast<const int*>(A->p), static_cast<const int*>(A->i),
                         value_index.data()))
            throw std::runtime_error("CHOLMOD: the supernodal factor does not hold the matrix");
        split = RowSplit{};
        if (thread_count() >= 2 && fl >= parallel_flops) {
            RowSplit plan = plan_row_split(own.parent(), own.work());
            if (plan.parallel_time <= 0.85)
                own.set_bins(plan.bins);
        }
        use_own = true;
    }
};

SparseSolver::SparseSolver(LinearSolverKind kind) : m_kind(kind), m(std::make_unique<Impl>(kind)) {
    if (kind == LinearSolverKind::CholmodSimplicialOnly)
        m->own_flops = std::numeric_limits<double>::infinity();
}
SparseSolver::~SparseSolver() = default;
bool SparseSolver::analyzed() const {
    return is_cholmod(m_kind) ? m->L != nullptr : m->eigen_analyzed;
}

void SparseSolver::analyze(const SparsePattern& p) {
    m->clear();
    m->n = p.n;
    const std::size_t nnz = p.row.size();
    m->diag.assign(p.n, -1);
    for (std::size_t j = 0; j < p.n; ++j)
        for (int k = p.col_start[j]; k < p.col_start[j + 1]; ++k)
            if (p.row[k] == static_cast<int>(j))
                m->diag[j] = k;
    if (!is_cholmod(m_kind)) {
        const auto n = static_cast<Eigen::Index>(p.n);
        m->M = EigenMatrix(n, n);
        m->M.resizeNonZeros(static_cast<Eigen::Index>(nnz));
        std::memcpy(m->M.outerIndexPtr(), p.col_start.data(), (p.n + 1) * sizeof(int));
        std::memcpy(m->M.innerIndexPtr(), p.row.data(), nnz * sizeof(int));
        std::fill(m->M.valuePtr(), m->M.valuePtr() + nnz, 0.0);
        if (m_kind == LinearSolverKind::EigenLdlt) {
            m->ldlt.analyzePattern(m->M);
            m_ordering = "AMD (Eigen)";
        } else {
            m->ic.analyzePattern(m->M);
            m_ordering = "AMD (Eigen), incomplete Cholesky";
        }
        m->eigen_analyzed = true;
        return;
    }
    const int method = m->analyze_cholmod(p, m_kind == LinearSolverKind::CholmodSupernodal);
    m_ordering = method == CHOLMOD_AMD     ? "AMD"
                 : method == CHOLMOD_METIS ? "METIS"
                                           : "nested dissection";
    if (factor_threads() == 2)
        m_ordering += ", two threads";
}

int SparseSolver::Impl::analyze_cholmod(const SparsePattern& p, bool supernodal) {
    const std::size_t nnz = p.row.size();
    auto sparse = [&](int stype) {
        cholmod_sparse* s = cholmod_allocate_sparse(p.n, p.n, nnz, 1, 1, stype, CHOLMOD_REAL, &c);
        if (!s)
            throw std::runtime_error("CHOLMOD: out of memory allocating the Hessian");
        return s;
    };
    auto analyse_in = [](cholmod_common& cc, cholmod_sparse* S, int method, int postorder) {
        cc.nmethods = 1;
        cc.method[0].ordering = method;
        cc.postorder = postorder;
        cholmod_factor* f = cholmod_analyze(S, &cc);
        if (!f || cc.status < 0)
            throw std::runtime_error("CHOLMOD: symbolic analysis failed");
        return f;
    };
    auto analyse = [&](cholmod_sparse* S, int method, int postorder) {
        return analyse_in(c, S, method, postorder);
    };
    // An ordering (with its postorder) of the pattern as given: its permutation, flops and
    // nonzeros of L.
    struct Ordering {
        int method = CHOLMOD_AMD;
        std::vector<int> perm;
        double fl = 0, lnz = 0;
    };
    struct Freed { // the pattern as given, freed however the analysis ends
        cholmod_sparse* s;
        cholmod_common* c;
        ~Freed() { cholmod_free_sparse(&s, c); }
    } given_guard{sparse(1), &c};
    cholmod_sparse* given = given_guard.s;
    std::memcpy(given->p, p.col_start.data(), (p.n + 1) * sizeof(int));
    std::memcpy(given->i, p.row.data(), nnz * sizeof(int));
    auto order_in = [&](cholmod_common& cc, cholmod_sparse* S, int method) {
        cholmod_factor* f = analyse_in(cc, S, method, 1);
        const auto* P = static_cast<const int*>(f->Perm);
        Ordering o{method, std::vector<int>(P, P + p.n), cc.fl, cc.lnz};
        cholmod_free_factor(&f, &cc);
        return o;
    };
    auto order = [&](int method) { return order_in(c, given, method); };
    // CHOLMOD's nested dissection, METIS bisections down to a fifth of the unknowns (below).
    const std::size_t nd_small = std::max<std::size_t>(200, p.n / 5);
    // Where the nested dissection below is all but certain to be tried (a pattern of 2 x 10^4
    // unknowns or more, for our two threads), it runs on a second thread beside AMD's ordering
    // on this one, on its own workspace and copy of the pattern: the analysis is serial, the
    // second core idle. METIS (a shared random state) never runs on both threads at once: the
    // METIS trial below waits for it first. The same orderings as one after the other.
    struct Speculative {
        cholmod_common cc; ///< the thread's workspace, and its copy S of the pattern
        cholmod_sparse* S = nullptr;
        std::thread thread;
        Ordering nd;
        std::exception_ptr error;
        Speculative() { start(cc); }
        ~Speculative() {
            wait();
            cholmod_free_sparse(&S, &cc);
            cholmod_finish(&cc);
        }
        void wait() {
            if (thread.joinable())
                thread.join();
        }
        Ordering take() {
            wait();
            if (error)
                std::rethrow_exception(error);
            return std::move(nd);
        }
    } speculative;
    const bool speculate =
        concurrent_analysis && !supernodal && thread_count() >= 2 && p.n >= 20000;
    if (speculate) {
        speculative.S = cholmod_copy_sparse(given, &speculative.cc);
        if (!speculative.S)
            throw std::runtime_error("CHOLMOD: out of memory copying the Hessian");
        speculative.cc.method[0].nd_small = nd_small;
        speculative.thread = std::thread([&] {
            try {
                speculative.nd = order_in(speculative.cc, speculative.S, CHOLMOD_NESDIS);
            } catch (...) {
                speculative.error = std::current_exception();
            }
        });
    }
    Ordering chosen = order(CHOLMOD_AMD);
    // METIS only where AMD's factor is dense for its size (flops per nonzero of L): on every
    // open patch measured AMD needed fewer flops (its flops/nnz(L) 10-230), and the cases METIS
    // won had 144 and 1 181 (periodic sliding cells); below 120 its analysis (4x AMD's) is
    // skipped. Also where our supernodal factorisation will run on two threads: the nested
    // dissection tried below for them (METIS's bisections at its top) takes its place (METIS's
    // own was 2.9 s of the 100 x 100 pull's 6.1 s analysis, and lost to it).
    const bool nested_dissection_next =
        !supernodal && thread_count() >= 2 && chosen.fl >= parallel_flops && chosen.fl >= own_flops;
    if (p.n >= 3000 && chosen.fl > 120 * chosen.lnz && !nested_dissection_next) {
        speculative.wait(); // METIS on one thread at a time (its result, or failure, unused)
        Ordering metis = order(CHOLMOD_METIS);
        if (metis.fl < chosen.fl)
            chosen = std::move(metis);
    }
    // The permuted matrix's pattern: entry (r, j) of the upper pattern goes to (pinv[r],
    // pinv[j]), into the upper triangle (simplicial) or the lower one (supernodal), rows sorted
    // within each column; slots[k]: where pattern slot k lands.
    auto permuted = [&](const std::vector<int>& pm, std::vector<int>& slots) {
        std::vector<int> pinv(p.n);
        for (std::size_t i = 0; i < p.n; ++i)
            pinv[static_cast<std::size_t>(pm[i])] = static_cast<int>(i);
        cholmod_sparse* S = sparse(supernodal ? -1 : 1);
        auto* Ap = static_cast<int*>(S->p);
        auto* Ai = static_cast<int*>(S->i);
        auto place = [&](int r, int j) { // (row, column) in the permuted storage
            int a = pinv[static_cast<std::size_t>(r)], b = pinv[static_cast<std::size_t>(j)];
            return supernodal == (a < b) ? std::pair{b, a} : std::pair{a, b};
        };
        std::fill(Ap, Ap + p.n + 1, 0);
        for (std::size_t j = 0; j < p.n; ++j)
            for (int k = p.col_start[j]; k < p.col_start[j + 1]; ++k)
                ++Ap[place(p.row[k], static_cast<int>(j)).second + 1];
        for (std::size_t j = 0; j < p.n; ++j)
            Ap[j + 1] += Ap[j];
        // Counting sort by row, then by column: columns come out with sorted rows.
        std::vector<std::pair<int, int>> entries(nnz); // (row, column) of each pattern slot
        std::vector<int> by_row(p.n + 1, 0), sorted(nnz), next(Ap, Ap + p.n);
        for (std::size_t j = 0; j < p.n; ++j)
            for (int k = p.col_start[j]; k < p.col_start[j + 1]; ++k) {
                entries[static_cast<std::size_t>(k)] = place(p.row[k], static_cast<int>(j));
                ++by_row[static_cast<std::size_t>(entries[static_cast<std::size_t>(k)].first) + 1];
            }
        for (std::size_t i = 0; i < p.n; ++i)
            by_row[i + 1] += by_row[i];
        for (std::size_t k = 0; k < nnz; ++k)
            sorted[static_cast<std::size_t>(by_row[static_cast<std::size_t>(entries[k].first)]++)] =
                static_cast<int>(k);
        slots.assign(nnz, -1);
        for (int k : sorted) {
            auto [r, j] = entries[static_cast<std::size_t>(k)];
            int at = next[static_cast<std::size_t>(j)]++;
            Ai[at] = r;
            slots[static_cast<std::size_t>(k)] = at;
        }
        return S;
    };
    // Natural order, no postorder: the permutation already is one.
    auto natural = [&](cholmod_sparse* S) {
        cholmod_factor* f = analyse(S, CHOLMOD_NATURAL, 0);
        if (f->ordering != CHOLMOD_NATURAL)
            throw std::runtime_error("CHOLMOD: the permuted matrix was reordered");
        return f;
    };
    perm = std::move(chosen.perm);
    A = permuted(perm, slot);
    fl = chosen.fl;
    lnz = chosen.lnz;
    // Two threads: AMD's elimination trees on these patches are a long chain with small
    // subtrees hanging off it (the 50 x 50 pull's: 0.93 of one thread's time at best), a nested
    // dissection's split in two at its top separator. CHOLMOD's (METIS bisections down to a
    // fifth of the unknowns, constrained AMD below) is tried beside the ordering chosen by
    // flops, and the one with the lower estimated time, flops times its plan's share, is kept.
    if (!supernodal && thread_count() >= 2 && fl >= parallel_flops) {
        split = plan_for(A);
        const double time = fl * (split.bins[0].empty() ? 1.0 : split.parallel_time);
        Ordering nd;
        if (speculate) {
            nd = speculative.take(); // the thread's, waited for if still running
        } else {
            c.method[0].nd_small = nd_small;
            nd = order(CHOLMOD_NESDIS);
            c.method[0].nd_small = 200; // CHOLMOD's default
        }
        std::vector<int> nd_slot;
        cholmod_sparse* S = permuted(nd.perm, nd_slot);
        RowSplit nd_split = plan_for(S);
        if (!nd_split.bins[0].empty() && nd.fl * nd_split.parallel_time < 0.95 * time) {
            cholmod_free_sparse(&A, &c);
            A = S;
            slot = std::move(nd_slot);
            perm = std::move(nd.perm);
            split = std::move(nd_split);
            fl = nd.fl;
            lnz = nd.lnz;
            chosen.method = CHOLMOD_NESDIS;
        } else {
            cholmod_free_sparse(&S, &c);
        }
    }
    const bool own_numeric = !supernodal && fl >= own_flops;
    if (own_numeric) // CHOLMOD's supernodal symbolic factor, for our numeric one
        c.supernodal = CHOLMOD_SUPERNODAL;
    L = natural(A); // the ordering kept, analysed once
    c.supernodal = supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
    if (own_numeric)
        own_supernodal();
    return chosen.method;
}

void SparseSolver::set_own_supernodal(double min_flops) {
    if (m_kind != LinearSolverKind::CholmodSimplicialOnly)
        m->own_flops = min_flops;
}

void SparseSolver::set_concurrent_analysis(bool on) {
    m->concurrent_analysis = on;
}

void SparseSolver::set_threads(int threads, double min_flops) {
    m->threads = threads;
    m->parallel_flops = min_flops;
}

int SparseSolver::factor_threads() const {
    if (m->use_own)
        return std::min(m->own.threads(), m->thread_count());
    return is_simplicial(m_kind) && m->thread_count() >= 2 && !m->split.bins[0].empty() &&
                   !m->split.bins[1].empty()
               ? 2
               : 1;
}

double SparseSolver::factor_nonzeros() const {
    return is_cholmod(m_kind) && m->L ? m->lnz : 0.0;
}

double SparseSolver::factor_flops() const {
    return is_cholmod(m_kind) && m->L ? m->fl : 0.0;
}

bool SparseSolver::factorize(const std::vector<double>& values, const std::vector<double>& shift) {
    if (m->n == 0) // nothing free: the empty matrix is positive definite
        return true;
    switch (m_kind) {
    case LinearSolverKind::EigenLdlt: {
        m->load(m->M.valuePtr(), values, shift);
        m->ldlt.factorize(m->M);
        if (m->ldlt.info() != Eigen::Success)
            return false;
        const EigenVector& D = m->ldlt.vectorD();
        for (Eigen::Index i = 0; i < D.size(); ++i)
            if (!(D[i] > 0))
                return false;
        return true;
    }
    case LinearSolverKind::ConjugateGradient:
        m->load(m->M.valuePtr(), values, shift);
        m->ic.factorize(m->M);
        return m->ic.info() == Eigen::Success;
    case LinearSolverKind::CholmodSimplicial:
    case LinearSolverKind::CholmodSimplicialOnly:
    case LinearSolverKind::CholmodSupernodal:
        break;
    }
    if (m->use_own) { // the values as they are, the shift in the factor's order
        const double* shift_p = nullptr;
        if (!shift.empty()) {
            m->pb.resize(m->n);
            for (std::size_t i = 0; i < m->n; ++i)
                m->pb[i] = shift[static_cast<std::size_t>(m->perm[i])];
            shift_p = m->pb.data();
        }
        return m->own.factorize(values.data(), shift_p, static_cast<double*>(m->L->x),
                                m->thread_count());
    }
    m->load_permuted(values, shift);
    if (is_simplicial(m_kind) && m->L->xtype != CHOLMOD_PATTERN && m->use_two_threads())
        return m->factorize_two_threads();
    int ok = cholmod_factorize(m->A, m->L, &m->c);
    if (!ok || m->c.status == CHOLMOD_NOT_POSDEF || m->L->minor < m->n)
        return false;
    if (!m->L->is_ll) { // LDL^T: check the sign of D ourselves
        const auto* Lp = static_cast<const int*>(m->L->p);
        const auto* Lx = static_cast<const double*>(m->L->x);
        for (std::size_t j = 0; j < m->n; ++j)
            if (!(Lx[Lp[j]] > 0))
                return false;
    }
    return true;
}

bool SparseSolver::solve(const std::vector<double>& b, std::vector<double>& x) {
    m_iterations = 0;
    m_converged = true;
    if (m->n == 0) { // CHOLMOD refuses a system of size 0; its solution is empty
        x.clear();
        return true;
    }
    const auto n = static_cast<Eigen::Index>(m->n);
    if (m_kind == LinearSolverKind::EigenLdlt) {
        EigenVector X = m->ldlt.solve(Eigen::Map<const EigenVector>(b.data(), n));
        x.assign(X.data(), X.data() + n);
        return true;
    }
    if (m_kind == LinearSolverKind::ConjugateGradient) {
        // Preconditioned conjugate gradients from zero, stopping at a relative residual of
        // 1e-10 or at negative curvature (p^T A p <= 0: the matrix is not positive definite).
        const auto A = m->M.selfadjointView<Eigen::Upper>();
        Eigen::Map<const EigenVector> B(b.data(), n);
        EigenVector X = EigenVector::Zero(n), R = B, Z = m->ic.solve(R), P = Z, AP(n);
        const double target = 1e-10 * B.norm();
        double rz = R.dot(Z);
        const int max_it = static_cast<int>(std::min<Eigen::Index>(10 * n + 10, 200000));
        bool ok = true;
        m_converged = !(R.norm() > target);
        for (int it = 0; it < max_it && !m_converged; ++it) {
            AP.noalias() = A * P;
            const double pap = P.dot(AP);
            if (!(pap > 0)) {
                ok = false;
                break;
            }
            const double alpha = rz / pap;
            X += alpha * P;
            R -= alpha * AP;
            m_iterations = it + 1;
            if (!(R.norm() > target)) {
                m_converged = true;
                break;
            }
            Z = m->ic.solve(R);
            const double rz_new = R.dot(Z);
            P = Z + (rz_new / rz) * P;
            rz = rz_new;
        }
        x.assign(X.data(), X.data() + n);
        return ok;
    }
    // The factor is of the permuted matrix: solve for P x from P b.
    m->pb.resize(m->n);
    for (std::size_t i = 0; i < m->n; ++i)
        m->pb[i] = b[static_cast<std::size_t>(m->perm[i])];
    if (m->use_own) {
        m->own.solve(m->pb.data(), static_cast<const double*>(m->L->x), m->thread_count());
        x.resize(m->n);
        for (std::size_t i = 0; i < m->n; ++i)
            x[static_cast<std::size_t>(m->perm[i])] = m->pb[i];
        return true;
    }
    cholmod_dense Bd{};
    Bd.nrow = m->n;
    Bd.ncol = 1;
    Bd.nzmax = m->n;
    Bd.d = m->n;
    Bd.x = m->pb.data();
    Bd.xtype = CHOLMOD_REAL;
    Bd.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, m->L, &Bd, &m->c);
    if (!X)
        throw std::runtime_error("CHOLMOD: solve failed");
    const auto* px = static_cast<const double*>(X->x);
    x.resize(m->n);
    for (std::size_t i = 0; i < m->n; ++i)
        x[static_cast<std::size_t>(m->perm[i])] = px[i];
    cholmod_free_dense(&X, &m->c);
    return true;
}

} // namespace pdw::sim

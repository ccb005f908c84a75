#include "sim/supernodal.hpp"

#include "sim/parallel.hpp"

#include <algorithm>
#include <barrier>
#include <cmath>
#include <cstddef>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define PDW_X86_KERNELS 1
#endif

namespace pdw::sim::detail {

namespace {

using std::size_t;

// C (m x n, column-major, leading dimension ldc) -= A (m x k) B (n x k)^T, or (store) C = -A
// B^T: the one dense kernel of the factorisation (the updates between supernodes and within
// one).

// Portable: four columns at a time, each an AXPY over the rows the compiler vectorises.
void gemm_sub_generic(int m, int n, int k, const double* A, int lda, const double* B, int ldb,
                      double* C, int ldc, bool store) {
    if (store)
        for (int j = 0; j < n; ++j)
            std::fill(C + static_cast<size_t>(j) * ldc, C + static_cast<size_t>(j) * ldc + m, 0.0);
    int j = 0;
    for (; j + 4 <= n; j += 4) {
        double* c0 = C + static_cast<size_t>(j) * ldc;
        double* c1 = c0 + ldc;
        double* c2 = c1 + ldc;
        double* c3 = c2 + ldc;
        for (int p = 0; p < k; ++p) {
            const double* a = A + static_cast<size_t>(p) * lda;
            const double* b = B + j + static_cast<size_t>(p) * ldb;
            const double b0 = b[0], b1 = b[1], b2 = b[2], b3 = b[3];
            for (int i = 0; i < m; ++i) {
                c0[i] -= a[i] * b0;
                c1[i] -= a[i] * b1;
                c2[i] -= a[i] * b2;
                c3[i] -= a[i] * b3;
            }
        }
    }
    for (; j < n; ++j) {
        double* c = C + static_cast<size_t>(j) * ldc;
        for (int p = 0; p < k; ++p) {
            const double* a = A + static_cast<size_t>(p) * lda;
            const double b = B[j + static_cast<size_t>(p) * ldb];
            for (int i = 0; i < m; ++i)
                c[i] -= a[i] * b;
        }
    }
}

#ifdef PDW_X86_KERNELS
#define PDW_AVX2 __attribute__((target("avx2,fma")))

// Tiles of C kept in registers across the k multiply-adds: 8 x 4 (eight accumulators), and the
// edges 4 x 4, 8 x 1 and 4 x 1.
// C's tile less the products, or (store) minus them.
PDW_AVX2 inline void put(double* to, __m256d v, bool store) {
    _mm256_storeu_pd(to, store ? _mm256_sub_pd(_mm256_setzero_pd(), v)
                               : _mm256_sub_pd(_mm256_loadu_pd(to), v));
}

PDW_AVX2 inline void tile8x4(int k, const double* a, int lda, const double* b, int ldb, double* c,
                             int ldc, bool store) {
    __m256d c00 = _mm256_setzero_pd(), c01 = c00, c02 = c00, c03 = c00;
    __m256d c10 = c00, c11 = c00, c12 = c00, c13 = c00;
    for (int p = 0; p < k; ++p, a += lda, b += ldb) {
        const __m256d a0 = _mm256_loadu_pd(a), a1 = _mm256_loadu_pd(a + 4);
        __m256d bb = _mm256_broadcast_sd(b);
        c00 = _mm256_fmadd_pd(a0, bb, c00);
        c10 = _mm256_fmadd_pd(a1, bb, c10);
        bb = _mm256_broadcast_sd(b + 1);
        c01 = _mm256_fmadd_pd(a0, bb, c01);
        c11 = _mm256_fmadd_pd(a1, bb, c11);
        bb = _mm256_broadcast_sd(b + 2);
        c02 = _mm256_fmadd_pd(a0, bb, c02);
        c12 = _mm256_fmadd_pd(a1, bb, c12);
        bb = _mm256_broadcast_sd(b + 3);
        c03 = _mm256_fmadd_pd(a0, bb, c03);
        c13 = _mm256_fmadd_pd(a1, bb, c13);
    }
    put(c, c00, store);
    put(c + 4, c10, store);
    c += ldc;
    put(c, c01, store);
    put(c + 4, c11, store);
    c += ldc;
    put(c, c02, store);
    put(c + 4, c12, store);
    c += ldc;
    put(c, c03, store);
    put(c + 4, c13, store);
}

PDW_AVX2 inline void tile4x4(int k, const double* a, int lda, const double* b, int ldb, double* c,
                             int ldc, bool store) {
    __m256d c0 = _mm256_setzero_pd(), c1 = c0, c2 = c0, c3 = c0;
    for (int p = 0; p < k; ++p, a += lda, b += ldb) {
        const __m256d a0 = _mm256_loadu_pd(a);
        c0 = _mm256_fmadd_pd(a0, _mm256_broadcast_sd(b), c0);
        c1 = _mm256_fmadd_pd(a0, _mm256_broadcast_sd(b + 1), c1);
        c2 = _mm256_fmadd_pd(a0, _mm256_broadcast_sd(b + 2), c2);
        c3 = _mm256_fmadd_pd(a0, _mm256_broadcast_sd(b + 3), c3);
    }
    put(c, c0, store);
    put(c + ldc, c1, store);
    put(c + 2 * static_cast<size_t>(ldc), c2, store);
    put(c + 3 * static_cast<size_t>(ldc), c3, store);
}

PDW_AVX2 inline void tile8x1(int k, const double* a, int lda, const double* b, int ldb, double* c,
                             bool store) {
    __m256d c0 = _mm256_setzero_pd(), c1 = c0;
    for (int p = 0; p < k; ++p, a += lda, b += ldb) {
        const __m256d bb = _mm256_broadcast_sd(b);
        c0 = _mm256_fmadd_pd(_mm256_loadu_pd(a), bb, c0);
        c1 = _mm256_fmadd_pd(_mm256_loadu_pd(a + 4), bb, c1);
    }
    put(c, c0, store);
    put(c + 4, c1, store);
}

PDW_AVX2 inline void tile4x1(int k, const double* a, int lda, const double* b, int ldb, double* c,
                             bool store) {
    __m256d c0 = _mm256_setzero_pd();
    for (int p = 0; p < k; ++p, a += lda, b += ldb)
        c0 = _mm256_fmadd_pd(_mm256_loadu_pd(a), _mm256_broadcast_sd(b), c0);
    put(c, c0, store);
}

PDW_AVX2 void gemm_sub_avx2(int m, int n, int k, const double* A, int lda, const double* B, int ldb,
                            double* C, int ldc, bool store) {
    const int m8 = m - m % 8, m4 = m - m % 4;
    auto rest = [&](int j) PDW_AVX2 { // rows m4 .. m of column j, scalar
        double* c = C + static_cast<size_t>(j) * ldc;
        for (int i = m4; i < m; ++i) {
            double s = 0;
            for (int p = 0; p < k; ++p)
                s += A[i + static_cast<size_t>(p) * lda] * B[j + static_cast<size_t>(p) * ldb];
            c[i] = store ? -s : c[i] - s;
        }
    };
    int j = 0;
    for (; j + 4 <= n; j += 4) {
        double* c = C + static_cast<size_t>(j) * ldc;
        for (int i = 0; i < m8; i += 8)
            tile8x4(k, A + i, lda, B + j, ldb, c + i, ldc, store);
        if (m4 > m8)
            tile4x4(k, A + m8, lda, B + j, ldb, c + m8, ldc, store);
        for (int jj = j; jj < j + 4; ++jj)
            rest(jj);
    }
    for (; j < n; ++j) {
        double* c = C + static_cast<size_t>(j) * ldc;
        for (int i = 0; i < m8; i += 8)
            tile8x1(k, A + i, lda, B + j, ldb, c + i, store);
        if (m4 > m8)
            tile4x1(k, A + m8, lda, B + j, ldb, c + m8, store);
        rest(j);
    }
}
#endif

bool have_avx2() {
#ifdef PDW_X86_KERNELS
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return false;
#endif
}

const bool HAVE_AVX2 = have_avx2();
bool use_avx2 = HAVE_AVX2; // SupernodalCholesky::use_generic_kernel

void gemm_sub(int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C,
              int ldc, bool store = false) {
    if (m <= 0 || n <= 0 || k <= 0)
        return;
#ifdef PDW_X86_KERNELS
    if (use_avx2)
        return gemm_sub_avx2(m, n, k, A, lda, B, ldb, C, ldc, store);
#endif
    gemm_sub_generic(m, n, k, A, lda, B, ldb, C, ldc, store);
}

// Columns of an update computed together: only the lower trapezoid of an update is needed
// (its square top is symmetric), so it goes in blocks of this many columns, each from its
// diagonal down.
constexpr int UPDATE_COLUMNS = 16;

// Supernodes above the bins of this many columns or more are factorised by both threads, in
// panels of SHARED_PANEL columns (three waits per panel).
constexpr int SHARED_FACTOR_COLUMNS = 128;
constexpr int SHARED_PANEL = 16;

// Columns of a supernode factorised together: the block's diagonal and the rows below by the
// unblocked method, the columns after it updated from them by gemm_sub. Four: the 50 x 50
// pull's two-thread factorisation 14.2 ms against 14.9 for 8, 15.8 for 16, 16.2 for 32 and
// 16.1 for 2 (the unblocked method's column operations give way to the kernel's tiles).
constexpr int PANEL = 4;

// The unblocked method on a panel, columns [c0, c1) of a block (leading dimension ld) whose
// earlier columns' updates are in: its diagonal block (rows [c0, c1)), then the rows [r0, r1)
// below it, which can go in parts and on another thread. False at a pivot not positive, or
// not a number (not positive definite).
bool factor_diagonal(double* X, int ld, int c0, int c1) {
    auto col = [&](int c) { return X + static_cast<size_t>(c) * ld; };
    for (int c = c0; c < c1; ++c) {
        double* xc = col(c);
        const double d = xc[c];
        if (!(d > 0))
            return false;
        const double l = std::sqrt(d);
        xc[c] = l;
        const double inv = 1 / l;
        for (int r = c + 1; r < c1; ++r)
            xc[r] *= inv;
        for (int cc = c + 1; cc < c1; ++cc) {
            double* xcc = col(cc);
            const double f = xc[cc];
            for (int r = cc; r < c1; ++r)
                xcc[r] -= f * xc[r];
        }
    }
    return true;
}

void solve_below(double* X, int ld, int c0, int c1, int r0, int r1) {
    auto col = [&](int c) { return X + static_cast<size_t>(c) * ld; };
    for (int c = c0; c < c1; ++c) {
        double* xc = col(c);
        const double inv = 1 / xc[c];
        for (int r = r0; r < r1; ++r)
            xc[r] *= inv;
        for (int cc = c + 1; cc < c1; ++cc) {
            double* xcc = col(cc);
            const double f = xc[cc];
            for (int r = r0; r < r1; ++r)
                xcc[r] -= f * xc[r];
        }
    }
}

// The diagonal blocks' unused upper triangle, zero as CHOLMOD leaves it.
void zero_upper(double* X, int ld, int nscol) {
    for (int c = 1; c < nscol; ++c)
        std::fill(X + static_cast<size_t>(c) * ld, X + static_cast<size_t>(c) * ld + c, 0.0);
}

} // namespace

const char* SupernodalCholesky::kernel_name() {
    return use_avx2 ? "avx2" : "generic";
}

void SupernodalCholesky::use_generic_kernel(bool generic) {
    use_avx2 = HAVE_AVX2 && !generic;
}

bool SupernodalCholesky::prepare(const SupernodalLayout& layout, const int* Ap, const int* Ai,
                                 const int* value_index) {
    m_l = layout;
    const int n = layout.n, ns = layout.nsuper;
    const int *super = layout.super, *pi = layout.pi, *rows = layout.rows;
    m_col_super.assign(static_cast<size_t>(n), -1);
    m_parent.assign(static_cast<size_t>(ns), -1);
    m_work.assign(static_cast<size_t>(ns), 0.0);
    m_max_update = 0;
    m_max_block = 0;
    m_max_rows = 0;
    for (int s = 0; s < ns; ++s)
        for (int c = super[s]; c < super[s + 1]; ++c)
            m_col_super[static_cast<size_t>(c)] = s;
    for (int s = 0; s < ns; ++s) {
        const int nscol = super[s + 1] - super[s], nsrow = pi[s + 1] - pi[s];
        if (nsrow < nscol)
            return false;
        for (int c = 0; c < nscol; ++c)
            if (rows[pi[s] + c] != super[s] + c)
                return false;
        m_max_block = std::max(m_max_block, static_cast<size_t>(nsrow) * nscol);
        m_max_rows = std::max(m_max_rows, static_cast<size_t>(nsrow));
        m_work[static_cast<size_t>(s)] += 0.5 * nsrow * nscol * static_cast<double>(nscol);
        if (nsrow > nscol)
            m_parent[static_cast<size_t>(s)] =
                m_col_super[static_cast<size_t>(rows[pi[s] + nscol])];
        // The updates it sends, each to the supernode of a run of its rows.
        for (int p = nscol; p < nsrow;) {
            const int t = m_col_super[static_cast<size_t>(rows[pi[s] + p])];
            int q = p;
            while (q < nsrow && rows[pi[s] + q] < super[t + 1])
                ++q;
            m_work[static_cast<size_t>(t)] += static_cast<double>(nsrow - p) * (q - p) * nscol;
            m_max_update = std::max(m_max_update, static_cast<size_t>(nsrow - p) * (q - p));
            p = q;
        }
    }
    // A's entries into the blocks: upper entry (i, j) is the factor's (j, i), column i.
    std::vector<int> count(static_cast<size_t>(ns) + 1, 0);
    for (int j = 0; j < n; ++j)
        for (int t = Ap[j]; t < Ap[j + 1]; ++t) {
            const int i = Ai[t];
            if (i < 0 || i > j)
                return false;
            ++count[static_cast<size_t>(m_col_super[static_cast<size_t>(i)]) + 1];
        }
    for (int s = 0; s < ns; ++s)
        count[static_cast<size_t>(s) + 1] += count[static_cast<size_t>(s)];
    m_scatter_start = count;
    const size_t nnz = static_cast<size_t>(count[static_cast<size_t>(ns)]);
    m_scatter_src.assign(nnz, 0);
    m_scatter_dst.assign(nnz, 0);
    for (int j = 0; j < n; ++j)
        for (int t = Ap[j]; t < Ap[j + 1]; ++t) {
            const int i = Ai[t];
            const int s = m_col_super[static_cast<size_t>(i)];
            const int* r0 = rows + pi[s];
            const int* r1 = rows + pi[s + 1];
            const int* at = std::lower_bound(r0, r1, j);
            if (at == r1 || *at != j)
                return false;
            const int nsrow = pi[s + 1] - pi[s];
            const size_t to = static_cast<size_t>(count[static_cast<size_t>(s)]++);
            m_scatter_src[to] = value_index ? value_index[t] : t;
            m_scatter_dst[to] = (i - super[s]) * nsrow + static_cast<int>(at - r0);
        }
    m_next.assign(static_cast<size_t>(ns), -1);
    m_pos.assign(static_cast<size_t>(ns), 0);
    for (auto& w : m_w) {
        w.map.assign(static_cast<size_t>(n), 0);
        w.head.assign(static_cast<size_t>(ns), -1);
        w.update.assign(m_max_update, 0.0);
    }
    for (auto& t : m_scratch)
        t.assign(m_max_rows, 0.0);
    m_bins[0].clear();
    m_bins[1].clear();
    m_top.clear();
    m_top_cols.clear();
    return true;
}

void SupernodalCholesky::set_bins(const std::vector<std::pair<int, int>>* bins) {
    m_top.clear();
    m_bins[0].clear();
    m_bins[1].clear();
    if (!bins || bins[0].empty() || bins[1].empty())
        return;
    std::vector<char> in_bin(static_cast<size_t>(m_l.nsuper), 0);
    for (int b = 0; b < 2; ++b) {
        m_bins[b] = bins[b];
        for (const auto& [begin, end] : bins[b])
            std::fill(in_bin.begin() + begin, in_bin.begin() + end, 1);
    }
    m_top_col.assign(static_cast<size_t>(m_l.n), 0);
    for (int s = 0; s < m_l.nsuper; ++s)
        if (!in_bin[static_cast<size_t>(s)]) {
            m_top.push_back(s);
            for (int c = m_l.super[s]; c < m_l.super[s + 1]; ++c) {
                m_top_col[static_cast<size_t>(c)] = 1;
                m_top_cols.push_back(c);
            }
        }
    m_w[1].acc.assign(m_max_block, 0.0);
    for (auto& p : m_part)
        p.assign(static_cast<size_t>(m_l.n), 0.0);
}

void SupernodalCholesky::scatter_a(int j, const double* Ax, double* x) const {
    double* X = x + m_l.px[j];
    const int nsrow = m_l.pi[j + 1] - m_l.pi[j], k1 = m_l.super[j], nscol = m_l.super[j + 1] - k1;
    std::fill(X, X + static_cast<size_t>(nsrow) * static_cast<size_t>(nscol), 0.0);
    for (int t = m_scatter_start[static_cast<size_t>(j)];
         t < m_scatter_start[static_cast<size_t>(j) + 1]; ++t)
        X[m_scatter_dst[static_cast<size_t>(t)]] = Ax[m_scatter_src[static_cast<size_t>(t)]];
    if (m_shift)
        for (int c = 0; c < nscol; ++c)
            X[static_cast<size_t>(c) * nsrow + c] += m_shift[k1 + c];
}

// Descendant k's update of supernode j (its rows from m_pos[k]: those in j's columns, and all
// after them) subtracted from `target` (j's block, or one like it, leading dimension ld), with
// map the places of j's rows. Returns where k's next update starts.
int SupernodalCholesky::update_from(int k, int j, const int* map, double* buffer, double* x,
                                    double* target, int ld) {
    const int *pi = m_l.pi, *rows = m_l.rows;
    const int nsrow = pi[k + 1] - pi[k], nscol = m_l.super[k + 1] - m_l.super[k];
    const int p = m_pos[static_cast<size_t>(k)], end_col = m_l.super[j + 1], k1 = m_l.super[j];
    const int* R = rows + pi[k] + p;
    int q = p;
    while (q < nsrow && rows[pi[k] + q] < end_col)
        ++q;
    const int n1 = q - p, n2 = nsrow - p;
    const double* Kx = x + m_l.px[k] + p;
    if (map[R[n2 - 1]] - map[R[0]] == n2 - 1 && R[n1 - 1] - R[0] == n1 - 1) {
        // Rows and columns both consecutive in j: straight into its block.
        double* to = target + map[R[0]] + static_cast<size_t>(R[0] - k1) * ld;
        for (int c = 0; c < n1; c += UPDATE_COLUMNS)
            gemm_sub(n2 - c, std::min(UPDATE_COLUMNS, n1 - c), nscol, Kx + c, nsrow, Kx + c, nsrow,
                     to + c + static_cast<size_t>(c) * ld, ld);
        return q;
    }
    double* C = buffer; // the trapezoid, column c from row c down
    for (int c = 0; c < n1; c += UPDATE_COLUMNS)
        gemm_sub(n2 - c, std::min(UPDATE_COLUMNS, n1 - c), nscol, Kx + c, nsrow, Kx + c, nsrow,
                 C + c + static_cast<size_t>(c) * n2, n2, true);
    for (int c = 0; c < n1; ++c) {
        double* to = target + static_cast<size_t>(R[c] - k1) * ld;
        const double* from = C + static_cast<size_t>(c) * n2;
        for (int r = c; r < n2; ++r)
            to[map[R[r]]] += from[r];
    }
    return q;
}

bool SupernodalCholesky::factor_block(int j, double* x) const {
    const int nsrow = m_l.pi[j + 1] - m_l.pi[j], nscol = m_l.super[j + 1] - m_l.super[j];
    double* X = x + m_l.px[j];
    for (int c0 = 0; c0 < nscol; c0 += PANEL) {
        const int c1 = std::min(c0 + PANEL, nscol);
        double* panel = X + static_cast<size_t>(c0) * nsrow;
        if (c0 > 0)
            gemm_sub(nsrow - c0, c1 - c0, c0, X + c0, nsrow, X + c0, nsrow, panel + c0, nsrow);
        if (!factor_diagonal(X, nsrow, c0, c1))
            return false;
        solve_below(X, nsrow, c0, c1, c1, nsrow);
    }
    zero_upper(X, nsrow, nscol);
    return true;
}

// k's next update, from its row p: onto the list of the supernode that row is in.
void SupernodalCholesky::push(int k, int p, int* head) {
    m_pos[static_cast<size_t>(k)] = p;
    if (p >= m_l.pi[k + 1] - m_l.pi[k])
        return;
    const int t = m_col_super[static_cast<size_t>(m_l.rows[m_l.pi[k] + p])];
    m_next[static_cast<size_t>(k)] = head[t];
    head[t] = k;
}

bool SupernodalCholesky::supernode(int j, Work& w, double* x, const double* Ax, int* head) {
    const int psi = m_l.pi[j], nsrow = m_l.pi[j + 1] - psi;
    for (int i = 0; i < nsrow; ++i)
        w.map[static_cast<size_t>(m_l.rows[psi + i])] = i;
    scatter_a(j, Ax, x);
    for (int k = head[j]; k >= 0;) {
        const int next = m_next[static_cast<size_t>(k)];
        push(k, update_from(k, j, w.map.data(), w.update.data(), x, x + m_l.px[j], nsrow), head);
        k = next;
    }
    head[j] = -1;
    if (!factor_block(j, x))
        return false;
    push(j, m_l.super[j + 1] - m_l.super[j], head);
    return true;
}

bool SupernodalCholesky::factorize(const double* Ax, const double* shift, double* x,
                                   int max_threads) {
    m_shift = shift;
    if (threads() == 2 && max_threads >= 2)
        return factorize_two_threads(Ax, x);
    Work& w = m_w[0];
    std::fill(w.head.begin(), w.head.end(), -1);
    for (int j = 0; j < m_l.nsuper; ++j)
        if (!supernode(j, w, x, Ax, w.head.data()))
            return false;
    return true;
}

// The bins' supernodes at once, each thread with its own lists (a bin's supernodes update only
// its own and those above the bins). Then each supernode above the bins in turn: the first
// thread gathers its updates from both threads' lists and splits them by their multiply-adds,
// each thread computes its share (the second into a block of its own, added after), and the
// first factorises the block.
bool SupernodalCholesky::factorize_two_threads(const double* Ax, double* x) {
    for (auto& w : m_w)
        std::fill(w.head.begin(), w.head.end(), -1);
    bool failed[2] = {false, false};
    bool stop = false;
    std::vector<int> share[2];
    std::barrier sync(2);
    // A large supernode above the bins factorised by both threads: panel by panel, each
    // thread its half of the rows below the panel (the first thread the panel's own rows and
    // diagonal block); the same operations on each entry as factor_block's with panels of
    // SHARED_PANEL columns.
    bool bad = false;
    auto factor_together = [&](int j, int b) {
        const int nsrow = m_l.pi[j + 1] - m_l.pi[j], nscol = m_l.super[j + 1] - m_l.super[j];
        double* X = x + m_l.px[j];
        auto col = [&](int c) { return X + static_cast<size_t>(c) * nsrow; };
        for (int c0 = 0; c0 < nscol; c0 += SHARED_PANEL) {
            const int c1 = std::min(c0 + SHARED_PANEL, nscol);
            const int mid = c1 + (nsrow - c1) / 2;
            const int lo = b == 0 ? c0 : mid, hi = b == 0 ? mid : nsrow;
            if (c0 > 0)
                gemm_sub(hi - lo, c1 - c0, c0, X + lo, nsrow, X + c0, nsrow, col(c0) + lo, nsrow);
            sync.arrive_and_wait(); // the panel's columns up to date (and the share added)
            if (b == 0 && !factor_diagonal(X, nsrow, c0, c1))
                bad = true;
            sync.arrive_and_wait(); // the diagonal block factorised (or refused)
            if (bad)
                return false;
            solve_below(X, nsrow, c0, c1, std::max(lo, c1), hi);
            sync.arrive_and_wait(); // the panel's rows below done: the next panel's updates
        }
        if (b == 0)
            zero_upper(X, nsrow, nscol);
        return true;
    };
    int* head0 = m_w[0].head.data();
    const int* head1 = m_w[1].head.data();
    auto run = [&](int b) {
        Work& w = m_w[b];
        for (const auto& [begin, end] : m_bins[b]) {
            for (int j = begin; j < end && !failed[b]; ++j)
                failed[b] = !supernode(j, w, x, Ax, w.head.data());
        }
        sync.arrive_and_wait();
        if (failed[0] || failed[1])
            return;
        for (const int j : m_top) {
            const int nsrow = m_l.pi[j + 1] - m_l.pi[j];
            const size_t block =
                static_cast<size_t>(nsrow) * static_cast<size_t>(m_l.super[j + 1] - m_l.super[j]);
            if (b == 0 && !stop) {
                for (int i = 0; i < nsrow; ++i)
                    w.map[static_cast<size_t>(m_l.rows[m_l.pi[j] + i])] = i;
                scatter_a(j, Ax, x);
                share[0].clear();
                share[1].clear();
                double load[2] = {0, 0};
                for (const int* h : {static_cast<const int*>(head0), head1})
                    for (int k = h[j]; k >= 0; k = m_next[static_cast<size_t>(k)]) {
                        const int nk = m_l.pi[k + 1] - m_l.pi[k] - m_pos[static_cast<size_t>(k)];
                        const double cost =
                            static_cast<double>(nk) * nk * (m_l.super[k + 1] - m_l.super[k]);
                        const int t = load[1] < load[0] ? 1 : 0;
                        load[t] += cost;
                        share[t].push_back(k);
                    }
                head0[j] = -1;
            }
            sync.arrive_and_wait(); // the first thread's writes above (or its stop) seen
            if (stop)
                return;
            const int* map = m_w[0].map.data();
            if (b == 0) {
                for (const int k : share[0])
                    m_pos[static_cast<size_t>(k)] =
                        update_from(k, j, map, w.update.data(), x, x + m_l.px[j], nsrow);
            } else {
                std::fill(w.acc.begin(), w.acc.begin() + static_cast<std::ptrdiff_t>(block), 0.0);
                for (const int k : share[1])
                    m_pos[static_cast<size_t>(k)] =
                        update_from(k, j, map, w.update.data(), x, w.acc.data(), nsrow);
            }
            sync.arrive_and_wait(); // both shares done
            const bool together = m_l.super[j + 1] - m_l.super[j] >= SHARED_FACTOR_COLUMNS;
            if (b == 1 && !together)
                continue;
            // The second thread's share added (half by each thread where both factorise).
            double* X = x + m_l.px[j];
            const double* acc = m_w[1].acc.data();
            for (size_t t = together && b == 1 ? block / 2 : 0;
                 t < (together && b == 0 ? block / 2 : block); ++t)
                X[t] += acc[t];
            const bool ok = together ? factor_together(j, b) : factor_block(j, x);
            if (b == 1)
                continue;
            for (const auto& s : share)
                for (const int k : s)
                    push(k, m_pos[static_cast<size_t>(k)], head0);
            if (ok)
                push(j, m_l.super[j + 1] - m_l.super[j], head0);
            else
                failed[0] = stop = true; // both leave at the next supernode's first wait
        }
    };
    on_threads(2, [&](std::size_t t) { run(static_cast<int>(t)); });
    return !failed[0] && !failed[1];
}

// Supernode s's part of L y = b: its columns' entries of y by forward substitution on the
// diagonal block, then what they subtract from its rows below, from y, or (top_part not null)
// for the rows above the bins from top_part (added, subtracted from y once both threads are
// done). t: scratch of the supernode's rows.
void SupernodalCholesky::forward(int s, const double* x, double* y, double* top_part,
                                 double* t) const {
    const double* X = x + m_l.px[s];
    const int nsrow = m_l.pi[s + 1] - m_l.pi[s], k1 = m_l.super[s], nscol = m_l.super[s + 1] - k1;
    const int below = nsrow - nscol;
    double* ys = y + k1;
    std::fill(t, t + below, 0.0);
    for (int c = 0; c < nscol; ++c) {
        const double* col = X + static_cast<size_t>(c) * nsrow;
        const double v = ys[c] / col[c];
        ys[c] = v;
        for (int r = c + 1; r < nscol; ++r)
            ys[r] -= col[r] * v;
        const double* low = col + nscol;
        for (int r = 0; r < below; ++r)
            t[r] += low[r] * v;
    }
    const int* rows = m_l.rows + m_l.pi[s] + nscol;
    for (int r = 0; r < below; ++r) {
        const int i = rows[r];
        if (top_part && m_top_col[static_cast<size_t>(i)])
            top_part[i] += t[r];
        else
            y[i] -= t[r];
    }
}

// Supernode s's part of L^T y = b (its rows below already solved): its columns' entries, less
// the rows below times its columns of L, by back substitution on the diagonal block.
void SupernodalCholesky::backward(int s, const double* x, double* y, double* t) const {
    const double* X = x + m_l.px[s];
    const int nsrow = m_l.pi[s + 1] - m_l.pi[s], k1 = m_l.super[s], nscol = m_l.super[s + 1] - k1;
    const int below = nsrow - nscol;
    double* ys = y + k1;
    const int* rows = m_l.rows + m_l.pi[s] + nscol;
    for (int r = 0; r < below; ++r)
        t[r] = y[rows[r]];
    for (int c = nscol - 1; c >= 0; --c) {
        const double* col = X + static_cast<size_t>(c) * nsrow;
        const double* low = col + nscol;
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0; // four sums: the loop is bound by their adds
        int r = 0;
        for (; r + 4 <= below; r += 4) {
            s0 += low[r] * t[r];
            s1 += low[r + 1] * t[r + 1];
            s2 += low[r + 2] * t[r + 2];
            s3 += low[r + 3] * t[r + 3];
        }
        for (; r < below; ++r)
            s0 += low[r] * t[r];
        double v = ys[c] - ((s0 + s1) + (s2 + s3));
        for (int q = c + 1; q < nscol; ++q)
            v -= col[q] * ys[q];
        ys[c] = v / col[c];
    }
}

// Two threads: forward, the bins at once (their updates of the rows above the bins kept apart),
// then the supernodes above; backward, those first, then the bins at once (each reads only its
// own rows and those above, final by then).
void SupernodalCholesky::solve(double* b, const double* x, int max_threads) {
    if (threads() < 2 || max_threads < 2) {
        for (int s = 0; s < m_l.nsuper; ++s)
            forward(s, x, b, nullptr, m_scratch[0].data());
        for (int s = m_l.nsuper - 1; s >= 0; --s)
            backward(s, x, b, m_scratch[0].data());
        return;
    }
    std::barrier sync(2);
    auto run = [&](int t) {
        double* part = m_part[t].data();
        double* scratch = m_scratch[t].data();
        for (const int c : m_top_cols)
            part[c] = 0;
        for (const auto& [begin, end] : m_bins[t])
            for (int s = begin; s < end; ++s)
                forward(s, x, b, part, scratch);
        sync.arrive_and_wait();
        if (t == 0) {
            for (const int c : m_top_cols)
                b[c] -= m_part[0][static_cast<size_t>(c)] + m_part[1][static_cast<size_t>(c)];
            for (const int s : m_top)
                forward(s, x, b, nullptr, scratch);
            for (auto s = m_top.rbegin(); s != m_top.rend(); ++s)
                backward(*s, x, b, scratch);
        }
        sync.arrive_and_wait();
        for (auto range = m_bins[t].rbegin(); range != m_bins[t].rend(); ++range)
            for (int s = range->second - 1; s >= range->first; --s)
                backward(s, x, b, scratch);
    };
    on_threads(2, [&](std::size_t t) { run(static_cast<int>(t)); });
}

} // namespace pdw::sim::detail

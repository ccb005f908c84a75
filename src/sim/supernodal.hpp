#pragma once
// A numeric supernodal Cholesky factorisation, ours, on the symbolic supernodal factor of
// CHOLMOD's analysis (internal to linear_solver.cpp; no CHOLMOD or Eigen in here). Left-looking
// by supernodes, as CHOLMOD's own, but with its dense kernels in this file (multiply-adds four
// columns by eight rows at a time, AVX2 where the machine has it, chosen when the program
// starts) instead of Debian's reference BLAS, and on two threads: the supernodes of two halves
// of the assembly tree at once, then the supernodes above them with the updates they receive
// shared between the threads, the largest factorised by both. The solve goes by the same
// halves. docs/simulation.md, "The solver", has the measurements.

#include <utility>
#include <vector>

namespace pdw::sim::detail {

/// A supernodal factor's structure, as CHOLMOD's analysis lays it out (borrowed arrays):
/// supernode s holds columns super[s] .. super[s + 1] - 1; its rows are rows[pi[s] ..
/// pi[s + 1]), increasing, its own columns first; its values start at x[px[s]], column-major,
/// pi[s + 1] - pi[s] of them per column. The upper triangle of each diagonal block is unused.
struct SupernodalLayout {
    int n = 0, nsuper = 0;
    const int *super = nullptr, *pi = nullptr, *px = nullptr, *rows = nullptr;
};

class SupernodalCholesky {
  public:
    /// Prepares the factorisation of the symmetric matrix whose upper triangle has the CSC
    /// pattern (Ap, Ai) (in the factor's order, rows sorted in each column) into `layout`, on
    /// one thread; entry t's value is factorize()'s Ax[value_index[t]] (Ax[t] where null).
    /// False where the pattern does not fit the layout (an entry outside the factor's
    /// pattern).
    bool prepare(const SupernodalLayout& layout, const int* Ap, const int* Ai,
                 const int* value_index = nullptr);
    /// The assembly tree (each supernode's parent, -1 at a root; a supernode's descendants come
    /// right before it) and each supernode's work in multiply-adds: its own factorisation and
    /// the updates it receives from its descendants. For planning the two threads.
    const std::vector<int>& parent() const { return m_parent; }
    const std::vector<double>& work() const { return m_work; }
    /// Two threads: the supernodes of bins[0] and bins[1] (ranges [begin, end) of whole
    /// subtrees) at once, then the others in increasing order. Empty bins: one thread.
    void set_bins(const std::vector<std::pair<int, int>>* bins);
    int threads() const { return m_bins[0].empty() || m_bins[1].empty() ? 1 : 2; }
    /// L with L L^T = A + diag(shift) into x (the layout's values) from A's values (as
    /// prepare() says) and the shift in the factor's order (none where null), on threads()
    /// threads or `max_threads` if fewer. False where the matrix is not positive definite (a
    /// diagonal pivot not positive, or not a number); x is then partly written.
    bool factorize(const double* Ax, const double* shift, double* x, int max_threads = 2);
    /// Solves L L^T y = b in place (b in the factor's order), with x the values of the last
    /// successful factorize(), on as many threads as it ran.
    void solve(double* b, const double* x, int max_threads = 2);
    /// The dense kernel in use: "avx2" or "generic".
    static const char* kernel_name();
    /// The portable kernel even where AVX2 is there (tests; not while a factorisation runs).
    static void use_generic_kernel(bool generic);

  private:
    struct Work {                   // one thread's
        std::vector<int> map;       ///< per row: its place in the supernode being computed
        std::vector<int> head;      ///< per supernode: first descendant due to update it
        std::vector<double> update; ///< one descendant's update before it is scattered
        std::vector<double> acc;    ///< the second thread's share of a top supernode's updates
    };
    bool supernode(int j, Work& w, double* x, const double* Ax, int* head);
    int update_from(int k, int j, const int* map, double* buffer, double* x, double* target,
                    int ld);
    void scatter_a(int j, const double* Ax, double* x) const;
    bool factor_block(int j, double* x) const;
    void push(int k, int p, int* head);
    bool factorize_two_threads(const double* Ax, double* x);

    void forward(int s, const double* x, double* y, double* top_part, double* t) const;
    void backward(int s, const double* x, double* y, double* t) const;

    SupernodalLayout m_l;
    const double* m_shift = nullptr; ///< the factorisation's, in the factor's order
    std::vector<char> m_top_col;     ///< per column: in a supernode above the bins
    std::vector<int> m_top_cols;
    std::vector<double> m_part[2]; ///< per thread: its updates of the rows above the bins
    std::vector<double> m_scratch[2];
    std::size_t m_max_rows = 0;
    std::vector<int> m_col_super; ///< per column: its supernode
    std::vector<int> m_parent;
    std::vector<double> m_work;
    std::vector<int> m_scatter_start, m_scatter_src, m_scatter_dst; ///< A's entries per supernode
    std::vector<int> m_next, m_pos; ///< per supernode: its list's next, its next row to update
    std::vector<std::pair<int, int>> m_bins[2];
    std::vector<int> m_top;
    std::size_t m_max_update = 0, m_max_block = 0;
    Work m_w[2];
};

} // namespace pdw::sim::detail

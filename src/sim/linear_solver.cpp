#include "sim/linear_solver.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <cholmod.h>
#include <cmath>
#include <cstring>
#include <stdexcept>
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
    {LinearSolverKind::CholmodSupernodal, "cholmod-supernodal"},
    {LinearSolverKind::EigenLdlt, "eigen-ldlt"},
    {LinearSolverKind::ConjugateGradient, "cg"},
};
bool is_cholmod(LinearSolverKind k) {
    return k == LinearSolverKind::CholmodSimplicial || k == LinearSolverKind::CholmodSupernodal;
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
    explicit Impl(LinearSolverKind kind) {
        cholmod_start(&c);
        c.print = 0;
        c.error_handler = nullptr;
        // Supernodal runs dense BLAS on the supernodes: Debian's reference BLAS unless an
        // optimised one is installed (docs/simulation.md).
        c.supernodal =
            kind == LinearSolverKind::CholmodSupernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
        c.final_ll = 1; // LL^T: fails on indefinite matrices
        c.quick_return_if_not_posdef = 1;
    }
    ~Impl() {
        clear();
        cholmod_finish(&c);
    }
    void clear() {
        if (L)
            cholmod_free_factor(&L, &c);
        if (A)
            cholmod_free_sparse(&A, &c);
        eigen_analyzed = false;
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
    /// supercells METIS 10x fewer). Returns the one used.
    int analyze_cholmod(const SparsePattern& p, bool supernodal);
};

SparseSolver::SparseSolver(LinearSolverKind kind) : m_kind(kind), m(std::make_unique<Impl>(kind)) {}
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
    m_ordering = m->analyze_cholmod(p, m_kind == LinearSolverKind::CholmodSupernodal) == CHOLMOD_AMD
                     ? "AMD"
                     : "METIS";
}

int SparseSolver::Impl::analyze_cholmod(const SparsePattern& p, bool supernodal) {
    const std::size_t nnz = p.row.size();
    auto sparse = [&](int stype) {
        cholmod_sparse* s = cholmod_allocate_sparse(p.n, p.n, nnz, 1, 1, stype, CHOLMOD_REAL, &c);
        if (!s)
            throw std::runtime_error("CHOLMOD: out of memory allocating the Hessian");
        return s;
    };
    auto analyse = [&](int method, int postorder) {
        c.nmethods = 1;
        c.method[0].ordering = method;
        c.postorder = postorder;
        cholmod_factor* f = cholmod_analyze(A, &c);
        if (!f || c.status < 0)
            throw std::runtime_error("CHOLMOD: symbolic analysis failed");
        return f;
    };
    // The ordering (with its postorder) of the pattern as given.
    A = sparse(1);
    std::memcpy(A->p, p.col_start.data(), (p.n + 1) * sizeof(int));
    std::memcpy(A->i, p.row.data(), nnz * sizeof(int));
    int ordering = CHOLMOD_AMD;
    L = analyse(CHOLMOD_AMD, 1);
    const auto* P = static_cast<const int*>(L->Perm);
    perm.assign(P, P + p.n);
    cholmod_free_factor(&L, &c);
    // METIS only where AMD's factor is dense for its size (flops per nonzero of L): on every
    // open patch measured AMD needed fewer flops (its flops/nnz(L) 10-230), and the cases METIS
    // won had 144 and 1 181 (periodic sliding cells); below 120 its analysis (4x AMD's) is
    // skipped.
    if (p.n >= 3000 && c.fl > 120 * c.lnz) {
        const double amd_flops = c.fl;
        L = analyse(CHOLMOD_METIS, 1);
        if (c.fl < amd_flops) {
            P = static_cast<const int*>(L->Perm);
            perm.assign(P, P + p.n);
            ordering = CHOLMOD_METIS;
        }
        cholmod_free_factor(&L, &c);
    }
    cholmod_free_sparse(&A, &c);
    // The permuted matrix's pattern: entry (r, j) of the upper pattern goes to (pinv[r],
    // pinv[j]), into the upper triangle (simplicial) or the lower one (supernodal), rows sorted
    // within each column.
    std::vector<int> pinv(p.n);
    for (std::size_t i = 0; i < p.n; ++i)
        pinv[static_cast<std::size_t>(perm[i])] = static_cast<int>(i);
    A = sparse(supernodal ? -1 : 1);
    auto* Ap = static_cast<int*>(A->p);
    auto* Ai = static_cast<int*>(A->i);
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
    std::vector<int> by_row(p.n + 1, 0), order(nnz), next(Ap, Ap + p.n);
    for (std::size_t j = 0; j < p.n; ++j)
        for (int k = p.col_start[j]; k < p.col_start[j + 1]; ++k) {
            entries[static_cast<std::size_t>(k)] = place(p.row[k], static_cast<int>(j));
            ++by_row[static_cast<std::size_t>(entries[static_cast<std::size_t>(k)].first) + 1];
        }
    for (std::size_t i = 0; i < p.n; ++i)
        by_row[i + 1] += by_row[i];
    for (std::size_t k = 0; k < nnz; ++k)
        order[static_cast<std::size_t>(by_row[static_cast<std::size_t>(entries[k].first)]++)] =
            static_cast<int>(k);
    slot.assign(nnz, -1);
    for (int k : order) {
        auto [r, j] = entries[static_cast<std::size_t>(k)];
        int at = next[static_cast<std::size_t>(j)]++;
        Ai[at] = r;
        slot[static_cast<std::size_t>(k)] = at;
    }
    // Natural order, no postorder: the permutation above already is one.
    L = analyse(CHOLMOD_NATURAL, 0);
    if (L->ordering != CHOLMOD_NATURAL)
        throw std::runtime_error("CHOLMOD: the permuted matrix was reordered");
    return ordering;
}

double SparseSolver::factor_nonzeros() const {
    return is_cholmod(m_kind) && m->L ? m->c.lnz : 0.0;
}

double SparseSolver::factor_flops() const {
    return is_cholmod(m_kind) && m->L ? m->c.fl : 0.0;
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
    case LinearSolverKind::CholmodSupernodal:
        break;
    }
    m->load_permuted(values, shift);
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

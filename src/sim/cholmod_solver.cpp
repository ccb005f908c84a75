#include "sim/cholmod_solver.hpp"

#include <cholmod.h>
#include <cstring>
#include <stdexcept>

namespace pdw::sim {

struct SparseCholesky::Impl {
    cholmod_common c{};
    cholmod_sparse* A = nullptr;
    cholmod_factor* L = nullptr;
    std::size_t n = 0;
    std::vector<int> diag; ///< slot of each diagonal entry
    Impl() {
        cholmod_start(&c);
        c.print = 0;
        c.error_handler = nullptr;
        c.supernodal = CHOLMOD_SIMPLICIAL; // no OpenBLAS on Debian by default; see docs
        c.final_ll = 1;                    // LL^T: fails on indefinite matrices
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
    }
};

SparseCholesky::SparseCholesky() : m(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;
bool SparseCholesky::analyzed() const {
    return m->L != nullptr;
}

void SparseCholesky::analyze(const SparsePattern& p) {
    m->clear();
    m->n = p.n;
    std::size_t nnz = p.row.size();
    m->A = cholmod_allocate_sparse(p.n, p.n, nnz, 1, 1, 1, CHOLMOD_REAL, &m->c);
    if (!m->A)
        throw std::runtime_error("CHOLMOD: out of memory allocating the Hessian");
    auto* Ap = static_cast<int*>(m->A->p);
    auto* Ai = static_cast<int*>(m->A->i);
    std::memcpy(Ap, p.col_start.data(), (p.n + 1) * sizeof(int));
    std::memcpy(Ai, p.row.data(), nnz * sizeof(int));
    m->diag.assign(p.n, -1);
    for (std::size_t j = 0; j < p.n; ++j)
        for (int k = p.col_start[j]; k < p.col_start[j + 1]; ++k)
            if (p.row[k] == static_cast<int>(j))
                m->diag[j] = k;
    m->c.nmethods = 1;
    // The ordering decides the cost on woven grids (AMD fills ~15x more than METIS at 1e5
    // DoFs); METIS's own overhead only pays off on larger systems.
    m->c.method[0].ordering = p.n >= 3000 ? CHOLMOD_METIS : CHOLMOD_AMD;
    m_ordering = p.n >= 3000 ? "METIS" : "AMD";
    m->c.postorder = 1;
    m->L = cholmod_analyze(m->A, &m->c);
    if (!m->L || m->c.status < 0)
        throw std::runtime_error("CHOLMOD: symbolic analysis failed");
}

bool SparseCholesky::factorize(const std::vector<double>& values,
                               const std::vector<double>& shift) {
    auto* Ax = static_cast<double*>(m->A->x);
    std::memcpy(Ax, values.data(), values.size() * sizeof(double));
    if (!shift.empty())
        for (std::size_t j = 0; j < m->n; ++j)
            Ax[m->diag[j]] += shift[j];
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

void SparseCholesky::solve(const std::vector<double>& b, std::vector<double>& x) {
    cholmod_dense B{};
    B.nrow = m->n;
    B.ncol = 1;
    B.nzmax = m->n;
    B.d = m->n;
    B.x = const_cast<double*>(b.data());
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, m->L, &B, &m->c);
    if (!X)
        throw std::runtime_error("CHOLMOD: solve failed");
    x.assign(static_cast<double*>(X->x), static_cast<double*>(X->x) + m->n);
    cholmod_free_dense(&X, &m->c);
}

} // namespace pdw::sim

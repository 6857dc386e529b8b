#include "sim/cholmod_solver.hpp"

#include <cstring>
#include <stdexcept>

#include <cholmod.h>

#include "sim/library_threads.hpp"

namespace impulse {

struct CholmodSolver::Impl {
  cholmod_common common;
  cholmod_sparse* A = nullptr;
  cholmod_factor* L = nullptr;
  cholmod_dense* B = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;  // solve2 workspace
  cholmod_dense* E = nullptr;  // solve2 workspace

  Impl() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    common.print = 0;
  }
  ~Impl() {
    release();
    cholmod_finish(&common);
  }
  void release() {
    if (A) cholmod_free_sparse(&A, &common);
    if (L) cholmod_free_factor(&L, &common);
    if (B) cholmod_free_dense(&B, &common);
    if (X) cholmod_free_dense(&X, &common);
    if (Y) cholmod_free_dense(&Y, &common);
    if (E) cholmod_free_dense(&E, &common);
  }
};

CholmodSolver::CholmodSolver() : impl_(std::make_unique<Impl>()) {
  use_single_threaded_blas();  // sim/library_threads.hpp: why
}
CholmodSolver::~CholmodSolver() = default;

bool CholmodSolver::analyzed() const { return impl_->L != nullptr; }

void CholmodSolver::analyze(const UpperPattern& pattern) {
  Impl& s = *impl_;
  s.release();
  const size_t n = pattern.n, nnz = pattern.row_idx.size();
  s.A = cholmod_allocate_sparse(n, n, nnz, /*sorted=*/1, /*packed=*/1, /*stype=*/1, CHOLMOD_REAL,
                                &s.common);
  if (!s.A) throw std::runtime_error("CHOLMOD could not allocate a " + std::to_string(n) +
                                     "x" + std::to_string(n) + " matrix");
  std::memcpy(s.A->p, pattern.col_ptr.data(), (n + 1) * sizeof(int));
  std::memcpy(s.A->i, pattern.row_idx.data(), nnz * sizeof(int));
  std::fill_n(static_cast<double*>(s.A->x), nnz, 0.0);
  s.L = cholmod_analyze(s.A, &s.common);
  if (!s.L || s.common.status < CHOLMOD_OK)
    throw std::runtime_error("CHOLMOD symbolic analysis failed (status " +
                             std::to_string(s.common.status) + ")");
  s.B = cholmod_zeros(n, 1, CHOLMOD_REAL, &s.common);
}

bool CholmodSolver::factorize(const std::vector<double>& values) {
  Impl& s = *impl_;
  if (!s.L) throw std::logic_error("CholmodSolver::factorize before analyze");
  std::memcpy(s.A->x, values.data(), values.size() * sizeof(double));
  {
    const ScopedSerialOpenMp serial;  // CHOLMOD's OpenMP teams: sim/library_threads.hpp
    cholmod_factorize(s.A, s.L, &s.common);
  }
  if (s.common.status == CHOLMOD_NOT_POSDEF) return false;
  if (s.common.status < CHOLMOD_OK)
    throw std::runtime_error("CHOLMOD factorization failed (status " +
                             std::to_string(s.common.status) + ")");
  return true;
}

void CholmodSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd* x) {
  Impl& s = *impl_;
  std::memcpy(s.B->x, b.data(), b.size() * sizeof(double));
  if (!cholmod_solve2(CHOLMOD_A, s.L, s.B, nullptr, &s.X, nullptr, &s.Y, &s.E, &s.common))
    throw std::runtime_error("CHOLMOD solve failed (status " + std::to_string(s.common.status) +
                             ")");
  x->resize(b.size());
  std::memcpy(x->data(), s.X->x, b.size() * sizeof(double));
}

double CholmodSolver::factor_nonzeros() const {
  const cholmod_factor* L = impl_->L;
  if (!L) return 0.0;
  if (L->is_super) {
    // Supernodal: sum of column-count * rows over supernodes.
    const int* super = static_cast<const int*>(L->super);
    const int* pi = static_cast<const int*>(L->pi);
    double nnz = 0.0;
    for (size_t k = 0; k < L->nsuper; ++k) {
      const double cols = super[k + 1] - super[k], rows = pi[k + 1] - pi[k];
      nnz += cols * rows - cols * (cols - 1) / 2.0;
    }
    return nnz;
  }
  return static_cast<double>(static_cast<const int*>(L->p)[L->n]);
}

}  // namespace impulse

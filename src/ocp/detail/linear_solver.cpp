#include "ocp/detail/linear_solver.hpp"

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Dense>
#include <cmath>
#include <utility>
#include <vector>

namespace longjump::ocp::detail {

namespace {

struct Content {
  int n = 0;
  std::vector<int> E, R;
  Eigen::MatrixXd ARE;                                   // |R| x |E|
  std::vector<std::vector<std::pair<int, double>>> AER;  // per e: (r, A(E[e], R[r])) != 0
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;               // of the Schur complement
  Eigen::MatrixXd S;
  Eigen::VectorXd bE, bR, xR;
  sunindextype lastFlag = 0;
};

Content* content(SUNLinearSolver s) { return static_cast<Content*>(s->content); }

SUNLinearSolver_Type getType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID getId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int initialize(SUNLinearSolver s) {
  content(s)->lastFlag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

int setup(SUNLinearSolver s, SUNMatrix A) {
  Content& c = *content(s);
  const int n = c.n;
  const double* a = SUNDenseMatrix_Data(A);  // column-major
  auto at = [&](int i, int j) { return a[static_cast<size_t>(j) * n + i]; };
  c.E.clear();
  c.R.clear();
  for (int i = 0; i < n; ++i) {
    bool explicitRow = at(i, i) == 1.0;
    for (size_t k = 0; explicitRow && k < c.E.size(); ++k)
      explicitRow = at(i, c.E[k]) == 0.0 && at(c.E[k], i) == 0.0;
    (explicitRow ? c.E : c.R).push_back(i);
  }
  const int ne = static_cast<int>(c.E.size()), nr = static_cast<int>(c.R.size());
  c.ARE.resize(nr, ne);
  c.AER.assign(ne, {});
  for (int e = 0; e < ne; ++e) {
    for (int r = 0; r < nr; ++r) {
      c.ARE(r, e) = at(c.R[r], c.E[e]);
      const double v = at(c.E[e], c.R[r]);
      if (v != 0.0) c.AER[e].emplace_back(r, v);
    }
  }
  c.S.resize(nr, nr);
  for (int r2 = 0; r2 < nr; ++r2)
    for (int r = 0; r < nr; ++r) c.S(r, r2) = at(c.R[r], c.R[r2]);
  for (int e = 0; e < ne; ++e)
    for (const auto& [r2, v] : c.AER[e]) c.S.col(r2) -= v * c.ARE.col(e);
  if (nr > 0) {
    c.lu.compute(c.S);
    const Eigen::MatrixXd& lu = c.lu.matrixLU();
    for (int k = 0; k < nr; ++k)
      if (!(std::abs(lu(k, k)) > 0) || !std::isfinite(lu(k, k))) {
        c.lastFlag = k + 1;
        return SUNLS_LUFACT_FAIL;
      }
  }
  c.bE.resize(ne);
  c.bR.resize(nr);
  c.lastFlag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

int solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  Content& c = *content(s);
  const double* bb = N_VGetArrayPointer(b);
  double* xx = N_VGetArrayPointer(x);
  const int ne = static_cast<int>(c.E.size()), nr = static_cast<int>(c.R.size());
  for (int e = 0; e < ne; ++e) c.bE[e] = bb[c.E[e]];
  for (int r = 0; r < nr; ++r) c.bR[r] = bb[c.R[r]];
  if (nr > 0) {
    c.bR.noalias() -= c.ARE * c.bE;
    c.xR = c.lu.solve(c.bR);
    for (int r = 0; r < nr; ++r) xx[c.R[r]] = c.xR[r];
  }
  for (int e = 0; e < ne; ++e) {
    double v = c.bE[e];
    for (const auto& [r, a] : c.AER[e]) v -= a * c.xR[r];
    xx[c.E[e]] = v;
  }
  c.lastFlag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

sunindextype lastFlag(SUNLinearSolver s) { return content(s)->lastFlag; }

int freeSolver(SUNLinearSolver s) {
  if (!s) return SUNLS_SUCCESS;
  delete content(s);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

}  // namespace

SUNLinearSolver makeStructuredDenseSolver(int n, SUNContext ctx) {
  SUNLinearSolver s = SUNLinSolNewEmpty(ctx);
  if (!s) return nullptr;
  s->ops->gettype = getType;
  s->ops->getid = getId;
  s->ops->initialize = initialize;
  s->ops->setup = setup;
  s->ops->solve = solve;
  s->ops->lastflag = lastFlag;
  s->ops->free = freeSolver;
  auto* c = new Content;
  c->n = n;
  s->content = c;
  return s;
}

}  // namespace longjump::ocp::detail

#pragma once
// A dense direct linear solver for CVODES' Newton matrix A = I - gamma J that first
// eliminates the "explicit" unknowns: those whose rows and columns of A restricted to each other
// form an identity block (A_EE = I: zero diagonal and zero mutual entries in J). For
// x = (q, qdot, tau) with qdot' = f and tau' = u, E = {q, tau} and only the qdot block remains:
//   S = A_RR - A_RE A_ER,  S x_R = b_R - A_RE b_E,  x_E = b_E - A_ER x_R.
// The structure is detected numerically at every setup, so the solver is exact for any matrix
// (no explicit unknowns: plain dense LU). CVODES calls the solve once per sensitivity vector and
// Newton iteration, which made SUNDIALS' dense back-substitution a third of the Jacobian time.
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

namespace longjump::ocp::detail {

SUNLinearSolver makeStructuredDenseSolver(int n, SUNContext ctx);

}  // namespace longjump::ocp::detail

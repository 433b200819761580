#pragma once
// What the BlockBfgs Hessian's element blocks learn besides the Gauss-Newton blocks of the
// least-squares terms (docs/ocp.md, "Constrained Gauss-Newton"): an option of SolverOptions,
// carried out by detail::BlockHessian.

namespace longjump::ocp {

enum class BlockUpdate {
  /// Powell-damped BFGS of the whole element from a scaled identity; reset to it on stagnation.
  Bfgs,
  /// No updates: the Gauss-Newton blocks of the least-squares terms alone, the curvature of
  /// the constraints dropped (constrained Gauss-Newton, Bock 1984; MUSCOD-II's choice for
  /// least-squares objectives). For tracking problems only: other terms get no curvature.
  None,
  /// Gauss-Newton alone until the iterate is nearly feasible, then a structured BFGS (Dennis,
  /// Gay & Welsch 1981) of the curvature Gauss-Newton leaves out, learnt from zero with Powell
  /// damping and reset to zero on stagnation.
  GaussNewtonBfgs,
};

}  // namespace longjump::ocp

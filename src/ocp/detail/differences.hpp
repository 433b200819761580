#pragma once
// Central finite differences along the entries of one argument of a vector function: the
// fallback for user functions (Lagrange integrands, transition maps) that bring no Jacobian.
#include <Eigen/Core>

namespace longjump::ocp::detail {

/// For every j with step(j) > 0: moves v[j] to v[j] + step(j) and v[j] - step(j), lets
/// `eval(out)` write the function at the current v (it reads v itself) into fPlus and fMinus,
/// restores v[j] exactly, and sets column j of `cols` to (fPlus - fMinus) over the step
/// actually taken (the representable one). Columns with step(j) <= 0 are left as they are.
template <class Step, class Eval, class Columns>
void centralDifferenceColumns(Eigen::VectorXd& v, Step step, Eval eval, Columns&& cols,
                              Eigen::VectorXd& fPlus, Eigen::VectorXd& fMinus) {
  for (int j = 0; j < v.size(); ++j) {
    const double d = step(j);
    if (!(d > 0)) continue;
    const double vj = v[j];
    v[j] = vj + d;
    const double hi = v[j];
    eval(fPlus);
    v[j] = vj - d;
    const double lo = v[j];
    eval(fMinus);
    v[j] = vj;
    cols.col(j) = (fPlus - fMinus) / (hi - lo);
  }
}

}  // namespace longjump::ocp::detail

#pragma once
// Structured Hessian of the Lagrangian for Ipopt's eval_h: one dense damped-BFGS block per
// element (an interval with its path constraints and objective parts, a transition, a point
// constraint, a Mayer term), updated with the element's own gradient differences at the same
// multipliers (partitioned quasi-Newton, as MUSCOD-II's block updates), plus Gauss-Newton
// blocks w J^T J for least-squares terms. BlockUpdate::None keeps only the Gauss-Newton blocks;
// BlockUpdate::GaussNewtonBfgs learns the rest into the element blocks from zero.
#include <Eigen/Core>
#include <vector>

#include "ocp/block_update.hpp"
#include "ocp/detail/layout.hpp"

namespace longjump::ocp::detail {

class BlockHessian {
 public:
  /// mode: what the blocks learn besides Gauss-Newton (ocp/block_update.hpp).
  BlockHessian(const Layout& layout, bool gaussNewton, BlockUpdate mode = BlockUpdate::Bfgs);

  int nnz() const { return static_cast<int>(rows_.size()); }
  const std::vector<int>& rows() const { return rows_; }  ///< lower triangle: row >= col
  const std::vector<int>& cols() const { return cols_; }

  /// Updates the blocks for the move to z (no-op if z is the last point). jac and gradParts
  /// are the Jacobian values and per-part objective gradients at z, lsqJac the least-squares
  /// residual Jacobians at z; lambda the constraint multipliers and sigma the objective
  /// factor given by Ipopt.
  void update(const Eigen::VectorXd& z, double sigma, const double* lambda,
              const Eigen::VectorXd& jac, const Eigen::VectorXd& gradParts,
              const std::vector<Eigen::MatrixXd>& lsqJac);
  /// Hessian values in the order of rows()/cols(): sum of the blocks plus sigma * Gauss-Newton.
  void values(double sigma, const std::vector<Eigen::MatrixXd>& lsqJac, double* out) const;

  /// Back to the initial scaled identity in every block (Shanno-Phua rescaled at the next
  /// update): the way out of a stagnating approximation (docs/ocp.md, "Block BFGS resets").
  void reset();

  /// GaussNewtonBfgs mode: whether the structured updates run (off: Gauss-Newton alone). The solver
  /// switches them on near feasibility, where the multipliers the updates use are meaningful.
  void setLearning(bool on) { learning_ = on; }
  bool learning() const { return learning_; }

  long updates = 0, skipped = 0, damped = 0, resets = 0;

 private:
  const Layout& L_;
  bool gaussNewton_;
  BlockUpdate mode_;
  double dampingThreshold_ = 0.2;            ///< Powell: damp when s'y < threshold s'Bs
  std::vector<Eigen::MatrixXd> B_;           ///< per element
  std::vector<bool> initialised_;            ///< first update scales B0
  std::vector<std::vector<int>> hessIndex_;  ///< per element: lower-triangle value indices
  std::vector<std::vector<int>> blockLocal_, partLocal_;  ///< local var index per column
  std::vector<std::vector<int>> gnIndex_;                 ///< per part (least squares)
  std::vector<int> rows_, cols_;
  bool learning_ = false;
  /// Block e to the scaled identity, to be Shanno-Phua rescaled at its next update.
  void setInitialBlock(size_t e);
  void dampedUpdate(Eigen::MatrixXd& M, const Eigen::VectorXd& s, const Eigen::VectorXd& y,
                    const Eigen::VectorXd& Bs, double sy, double sBs);
  void structuredUpdate(size_t e, Eigen::MatrixXd& S, const Eigen::VectorXd& s,
                        const Eigen::VectorXd& yS, double sigma,
                        const std::vector<Eigen::MatrixXd>& lsqJac);
  bool havePoint_ = false;
  Eigen::VectorXd z_, jac_, grad_;
};

}  // namespace longjump::ocp::detail

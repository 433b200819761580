#include "ocp/detail/hessian.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace longjump::ocp::detail {

namespace {
constexpr double kInitialScale = 0.1;
/// Scaled steps below this are integrator noise for the structured updates (rtol 1e-8).
constexpr double kNoiseStep = 1e-9;
long long key(int r, int c) { return (static_cast<long long>(r) << 32) | static_cast<unsigned>(c); }
}  // namespace

BlockHessian::BlockHessian(const Layout& L, bool gaussNewton, BlockUpdate mode)
    // Gauss-Newton alone and its structured complement are built on the Gauss-Newton blocks.
    : L_(L), gaussNewton_(gaussNewton || mode != BlockUpdate::Bfgs), mode_(mode) {
  std::unordered_map<long long, int> map;
  auto idx = [&](int r, int c) {
    if (r < c) std::swap(r, c);
    auto [it, inserted] = map.emplace(key(r, c), static_cast<int>(rows_.size()));
    if (inserted) {
      rows_.push_back(r);
      cols_.push_back(c);
    }
    return it->second;
  };
  const int ne = static_cast<int>(L.elements.size());
  B_.resize(ne);
  initialised_.assign(ne, false);
  hessIndex_.resize(ne);
  blockLocal_.resize(L.blocks.size());
  partLocal_.resize(L.parts.size());
  gnIndex_.resize(L.parts.size());
  for (int e = 0; e < ne; ++e) {
    const Element& el = L.elements[e];
    const int m = static_cast<int>(el.vars.size());
    setInitialBlock(e);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b) hessIndex_[e].push_back(idx(el.vars[a], el.vars[b]));
    auto local = [&](const std::vector<int>& cols) {
      std::vector<int> out;
      for (int c : cols)
        out.push_back(static_cast<int>(std::lower_bound(el.vars.begin(), el.vars.end(), c) -
                                       el.vars.begin()));
      return out;
    };
    for (int b : el.blocks) blockLocal_[b] = local(L.blocks[b].cols);
    for (int p : el.parts) partLocal_[p] = local(L.parts[p].cols);
  }
  if (gaussNewton_)
    for (size_t p = 0; p < L.parts.size(); ++p) {
      if (!L.parts[p].leastSquares) continue;
      const auto& cols = L.parts[p].cols;
      for (size_t a = 0; a < cols.size(); ++a)
        for (size_t b = 0; b <= a; ++b) gnIndex_[p].push_back(idx(cols[a], cols[b]));
    }
}

void BlockHessian::update(const Eigen::VectorXd& z, double sigma, const double* lambda,
                          const Eigen::VectorXd& jac, const Eigen::VectorXd& gradParts,
                          const std::vector<Eigen::MatrixXd>& lsqJac) {
  if (havePoint_ && z == z_) return;
  // Gauss-Newton alone learns nothing, nor does its structured complement before the solver
  // switches the learning on.
  const bool learns =
      mode_ == BlockUpdate::Bfgs || (mode_ == BlockUpdate::GaussNewtonBfgs && learning_);
  if (havePoint_ && learns) {
    for (size_t e = 0; e < L_.elements.size(); ++e) {
      const Element& el = L_.elements[e];
      const int m = static_cast<int>(el.vars.size());
      if (m == 0) continue;
      Eigen::VectorXd s(m), y = Eigen::VectorXd::Zero(m);
      for (int a = 0; a < m; ++a) s[a] = z[el.vars[a]] - z_[el.vars[a]];
      for (int b : el.blocks) {
        const Block& blk = L_.blocks[b];
        const int nc = static_cast<int>(blk.cols.size());
        const std::vector<int>& loc = blockLocal_[b];
        for (int r = 0; r < blk.rows; ++r) {
          const double lam = lambda[blk.row0 + r];
          if (lam == 0.0) continue;
          const int off = blk.offset + r * nc;
          for (int c = 0; c < nc; ++c) y[loc[c]] += lam * (jac[off + c] - jac_[off + c]);
        }
      }
      for (int p : el.parts) {
        const GradPart& gp = L_.parts[p];
        if (gaussNewton_ && gp.leastSquares) continue;
        const std::vector<int>& loc = partLocal_[p];
        for (size_t c = 0; c < gp.cols.size(); ++c)
          y[loc[c]] += sigma * (gradParts[gp.offset + c] - grad_[gp.offset + c]);
      }
      const double ss = s.squaredNorm();
      if (ss == 0.0) {
        ++skipped;
        continue;
      }
      Eigen::MatrixXd& B = B_[e];
      const double sy = s.dot(y);
      if (mode_ == BlockUpdate::GaussNewtonBfgs) {
        structuredUpdate(e, B, s, y, sigma, lsqJac);
        continue;
      }
      if (!initialised_[e]) {
        // Shanno-Phua scaling of the initial (scaled identity) matrix.
        initialised_[e] = true;
        if (sy > 0) {
          Eigen::VectorXd ys(m), ss_(m);
          for (int a = 0; a < m; ++a) {
            const double sc = L_.zs[el.vars[a]];
            ys[a] = y[a] * sc;
            ss_[a] = s[a] / sc;
          }
          const double gamma = ys.squaredNorm() / ys.dot(ss_);
          if (std::isfinite(gamma) && gamma > 0) B *= gamma;
        }
      }
      const Eigen::VectorXd Bs = B * s;
      const double sBs = s.dot(Bs);
      if (!(sBs > 0) || !std::isfinite(sBs)) {
        ++skipped;
        continue;
      }
      if (sy <= 1e-12 * sBs) {
        // No (or negative) curvature along s, e.g. an element that is linear in its variables:
        // remove the curvature along s instead of keeping a damped 20 % of it.
        B.noalias() -= (Bs * Bs.transpose()) / sBs;
        B = 0.5 * (B + B.transpose()).eval();
        ++damped;
        continue;
      }
      dampedUpdate(B, s, y, Bs, sy, sBs);
    }
  }
  z_ = z;
  jac_ = jac;
  grad_ = gradParts;
  havePoint_ = true;
}

void BlockHessian::structuredUpdate(size_t e, Eigen::MatrixXd& S, const Eigen::VectorXd& s,
                                    const Eigen::VectorXd& yS, double sigma,
                                    const std::vector<Eigen::MatrixXd>& lsqJac) {
  // Structured BFGS (Dennis, Gay & Welsch 1981; Dennis, Martinez & Tapia 1989): the element's
  // Hessian is G + S, with G the exact Gauss-Newton part at the new point and S the curvature
  // it leaves out (here the constraints'), learnt from zero. BFGS is applied to G + S with the
  // full secant y = G s + yS and the change goes into S, so that G + S satisfies the secant
  // condition along s; Powell damping where the curvature along s is too small.
  const Element& el = L_.elements[e];
  // Steps at the integrator's noise level (the end of a solve) carry no curvature.
  double sMax = 0;
  for (int a = 0; a < s.size(); ++a) sMax = std::max(sMax, std::abs(s[a]) / L_.zs[el.vars[a]]);
  if (sMax < kNoiseStep) {
    ++skipped;
    return;
  }
  Eigen::VectorXd Gs = Eigen::VectorXd::Zero(s.size());
  for (int p : el.parts) {
    const GradPart& gp = L_.parts[p];
    if (!gp.leastSquares || static_cast<size_t>(p) >= lsqJac.size() || lsqJac[p].size() == 0)
      continue;
    const std::vector<int>& loc = partLocal_[p];
    Eigen::VectorXd sp(loc.size());
    for (size_t c = 0; c < loc.size(); ++c) sp[c] = s[loc[c]];
    const Eigen::VectorXd g =
        sigma * L_.terms[gp.term].weight * (lsqJac[p].transpose() * (lsqJac[p] * sp));
    for (size_t c = 0; c < loc.size(); ++c) Gs[loc[c]] += g[c];
  }
  const Eigen::VectorXd y = Gs + yS;
  const Eigen::VectorXd Bs = Gs + S * s;
  const double sy = s.dot(y), sBs = s.dot(Bs);
  if (!std::isfinite(sy) || !std::isfinite(sBs) || !y.allFinite()) {
    ++skipped;
    return;
  }
  if (!(sBs > 0)) {
    // Nothing known along s yet (an element without least squares, S still zero there).
    if (sy > 0) {
      S.noalias() += (y * y.transpose()) / sy;
      ++updates;
    } else {
      ++skipped;
    }
    return;
  }
  dampedUpdate(S, s, y, Bs, sy, sBs);
}

void BlockHessian::dampedUpdate(Eigen::MatrixXd& M, const Eigen::VectorXd& s,
                                const Eigen::VectorXd& y, const Eigen::VectorXd& Bs, double sy,
                                double sBs) {
  // BFGS with Powell damping (Nocedal & Wright, Procedure 18.2): where s'y < threshold s'Bs,
  // y is blended with Bs so that the updated matrix stays positive definite along s. The
  // rank-two change goes into M (the whole block B, or the learnt part S of G + S).
  Eigen::VectorXd r = y;
  double sr = sy;
  const bool damp = sy < dampingThreshold_ * sBs;
  if (damp) {
    const double theta = (1 - dampingThreshold_) * sBs / (sBs - sy);
    r = theta * y + (1 - theta) * Bs;
    sr = s.dot(r);
  }
  if (!(sr > 0) || !r.allFinite()) {
    ++skipped;
    return;
  }
  M.noalias() += (r * r.transpose()) / sr;
  M.noalias() -= (Bs * Bs.transpose()) / sBs;
  M = 0.5 * (M + M.transpose()).eval();
  ++(damp ? damped : updates);
}

void BlockHessian::setInitialBlock(size_t e) {
  // kInitialScale x identity in the scaled variables (iterations on the textbook problems: 1 ->
  // 12/31/25/25, 0.1 -> 10/21/17/15, 0.01 -> 13/22/16/15; see BENCHMARKS.md).
  const Element& el = L_.elements[e];
  const int m = static_cast<int>(el.vars.size());
  B_[e] = Eigen::MatrixXd::Zero(m, m);
  initialised_[e] = false;
  // Gauss-Newton alone, or its complement learnt from zero: no curvature of its own yet.
  if (mode_ == BlockUpdate::None || mode_ == BlockUpdate::GaussNewtonBfgs) return;
  for (int a = 0; a < m; ++a) B_[e](a, a) = kInitialScale / (L_.zs[el.vars[a]] * L_.zs[el.vars[a]]);
}

void BlockHessian::reset() {
  for (size_t e = 0; e < B_.size(); ++e) setInitialBlock(e);
  ++resets;
}

void BlockHessian::values(double sigma, const std::vector<Eigen::MatrixXd>& lsqJac,
                          double* out) const {
  std::fill(out, out + rows_.size(), 0.0);
  for (size_t e = 0; e < B_.size(); ++e) {
    const Eigen::MatrixXd& B = B_[e];
    const int m = static_cast<int>(B.rows());
    const std::vector<int>& idx = hessIndex_[e];
    int q = 0;
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b) out[idx[q++]] += B(a, b);
  }
  if (!gaussNewton_) return;
  for (size_t p = 0; p < L_.parts.size(); ++p) {
    if (!L_.parts[p].leastSquares || lsqJac[p].size() == 0) continue;
    const double w = sigma * L_.terms[L_.parts[p].term].weight;
    const Eigen::MatrixXd H = w * (lsqJac[p].transpose() * lsqJac[p]);
    const std::vector<int>& idx = gnIndex_[p];
    int q = 0;
    for (int a = 0; a < H.rows(); ++a)
      for (int b = 0; b <= a; ++b) out[idx[q++]] += H(a, b);
  }
}

}  // namespace longjump::ocp::detail

// Positive definite reformulation of the rsp KKT solve (RSP_MATH 5.3): for
//   k = [H, B^T; B, 0]   (B = [J; A], n primal and m dual rows)
// the regularized matrix k_reg = [H, B^T; B, -dc I] is inverted through its primal Schur complement
//   S = H + B^T B / dc,  dx = S^{-1} (r_x + B^T r_y / dc),  dy = (B dx - r_y) / dc,
// with S factored by CHOLMOD's supernodal LL^T (BLAS-3 kernels, several times the flop rate of the
// simplicial LDL^T). S is positive definite whenever H is positive definite on ker B and dc is
// small (second-order sufficiency), a weaker condition than the quasi-definiteness LDL^T without
// pivoting needs. k_reg^{-1} is only a preconditioner: the caller iterates against the true k.
// The pattern of S and the product map are built once; values are refilled per factorization.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/sparse_solver.h"

namespace rsp::stages::rsp_detail {

class KktSchurSpd {
 public:
  // n: number of primal rows of the KKT matrices that will be passed (the rest are dual rows).
  KktSchurSpd(int n, core::SparseOrdering ordering = core::SparseOrdering::automatic);
  // Refills S from the KKT matrix k (full symmetric storage; the dual-dual block is ignored) and
  // factors it. The first call also builds the pattern and runs the symbolic analysis. Throws
  // Error(stage_failed) when S is not positive definite. diag_shift > 0 scales the diagonal of S by
  // (1 + diag_shift): makes a numerically semi-definite S (e.g. the global theta rotation at the zero
  // start, where H has only the proximal 1e-8 A_f on it) factorizable; GMRES against the true KKT
  // matrix absorbs the perturbation.
  void factorize(const core::SparseMatrix& k, double dc, double diag_shift = 0.0);
  // y = k_reg^{-1} r.
  Eigen::VectorXd apply(const Eigen::VectorXd& r) const;
  core::FactorStats stats() const { return solver_.stats(); }
  double dc() const { return dc_; }
  // CPU seconds of the phases of the last factorize() call (benchmark diagnostics).
  struct PhaseTimes {
    double pattern = 0, refill = 0, analyze = 0, numeric = 0;
  };
  const PhaseTimes& last_times() const { return times_; }

 private:
  void build_pattern(const core::SparseMatrix& k);

  int n_;
  core::SparseSolver solver_;
  core::SparseMatrix s_;                // lower triangle of S
  std::vector<int> b_outer_, b_rows_;   // B^T of the last factorized k (CSC by dual row)
  std::vector<double> b_vals_;
  double dc_ = 0;
  // S values: s[h_dst[i]] = k[h_src[i]] (H part); s[p_dst[i]] += k[p_a[i]] k[p_b[i]] / dc (B^T B part).
  std::vector<int> h_src_, h_dst_, p_a_, p_b_, p_dst_, diag_;
  bool analyzed_ = false;
  PhaseTimes times_;
};

}  // namespace rsp::stages::rsp_detail

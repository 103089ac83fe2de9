// The RSP objective Phi(u, v, theta): value, gradient and Hessian on a fixed pattern
// (paper 5.1.1, 5.1.2, 6.4.2, 6.6; RSP_MATH 5.1). x = [u (#V), v (#V), theta (#F)].
#pragma once
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/frame_field/frame_field.h"
#include "stages/rsp/rsp_options.h"

namespace rsp::stages {

class RspObjective {
 public:
  RspObjective(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
               const RspOptions& options, const RspTargets& targets);

  double value(const Eigen::VectorXd& x) const;
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const;
  // Hessian entries (row, col), duplicates summed, both triangles stored; values in the same order.
  const std::vector<std::pair<int, int>>& hessian_pattern() const { return pattern_; }
  void hessian_values(const Eigen::VectorXd& x, std::vector<double>& vals) const;
  // False when Phi is invariant under u -> u + const (then the solver adds a gauge).
  bool depends_on_constant_u() const;

 private:
  struct Face {  // Chebyshev per-face data
    int vtx[3];
    double sign[3];
    double area;
  };
  void chebyshev_terms(const Face& f, const Eigen::VectorXd& x, double& r, double& dr_dv, double& d2r_dv2) const;

  int nv_, nf_;
  RspOptions opt_;
  std::vector<double> vertex_area_, face_area_, aspect_;
  // Signed corner Dirichlet energy v^T L_s v (RSP_MATH 5.1): entries of L_s.
  std::vector<std::pair<int, int>> ls_rc_;
  std::vector<double> ls_val_;
  std::vector<Face> faces_;
  // constant diagonal parts: d_u, d_v, d_theta (Hessian diagonal of the quadratic terms)
  double cu_ = 0, cv_ = 0, ct_ = 0, cv0_ = 0;
  std::vector<std::pair<int, int>> pattern_;
};

}  // namespace rsp::stages

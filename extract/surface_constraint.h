// Where each vertex of an extracted quad mesh may move while staying on the input surface: shared
// by the optional smoothing (smooth.h) and the repair of inverted quads (untangle_quads.h).
// Internal to extract/.
//
// Classification of quad vertices:
// - fixed: cones and feature corners given by the caller (via qm.vertex_source), input feature
//   corners (feature degree != 2), irregular vertices (interior valence != 4, boundary != 3),
//   vertices with 1 or >= 3 incident quad feature edges;
// - curve: exactly 2 incident quad feature edges, on an input feature curve (a chain of input
//   feature/boundary edges between corners); projected onto that curve's polyline;
// - free: projected to the closest point of the input surface (CGAL AABB tree). This includes
//   vertices with 2 quad feature edges that lie on no input curve: a feature-tagged grid line
//   continued past the end of a curve (stage features trims curves at cusps; MAMBO S26 at 4k had
//   its one inverted quad there because such a vertex could not move).
#pragma once
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/mesh.h"
#include "extract/quad_mesh.h"

namespace rsp::extract {

class SurfaceConstraint {
 public:
  enum Kind { fixed = 0, curve = 1, free = 2 };

  // surface_edge_feature: #E of core::HalfedgeMesh(surface) (empty: boundary edges only);
  // fixed_surface_vertices: surface vertex ids. Throws Error(bad_input_data) on sizes that do not fit.
  // fix_irregular_interior = false: interior irregular vertices off the feature curves (valence-3
  // / 5 cones) are free too (relax_collapsed.h moves them; cones are not on the caller's list then).
  SurfaceConstraint(const QuadMesh& qm, const core::Mesh& surface, const std::vector<char>& surface_edge_feature,
                    const std::vector<int>& fixed_surface_vertices, bool fix_irregular_interior = true);
  ~SurfaceConstraint();
  SurfaceConstraint(const SurfaceConstraint&) = delete;
  SurfaceConstraint& operator=(const SurfaceConstraint&) = delete;

  Kind kind(int v) const { return static_cast<Kind>(kind_[v]); }
  bool used(int v) const { return !vertex_quads_[v].empty(); }
  // Onto v's feature curve (curve vertex) or the surface (otherwise).
  Eigen::Vector3d project(int v, const Eigen::Vector3d& x) const;
  Eigen::Vector3d closest_on_surface(const Eigen::Vector3d& x) const;
  // Unit normal of the surface triangle closest to x.
  Eigen::Vector3d surface_normal(const Eigen::Vector3d& x) const;
  double surface_distance(const Eigen::Vector3d& x) const;
  double curve_distance(int v, const Eigen::Vector3d& x) const;  // 0 unless a curve vertex
  bool has_surface() const;

  const std::vector<int>& vertex_quads(int v) const { return vertex_quads_[v]; }
  const std::vector<int>& neighbours(int v) const { return nbr_[v]; }             // edge neighbours
  const std::vector<int>& curve_neighbours(int v) const { return curve_nbr_[v]; }  // along feature edges
  int num_curves() const { return num_curves_; }
  int count(Kind k) const;

 private:
  struct Trees;
  std::unique_ptr<Trees> trees_;
  std::vector<int> kind_, vertex_curve_;
  std::vector<std::vector<int>> vertex_quads_, nbr_, curve_nbr_, curve_segments_;
  int num_curves_ = 0;
};

}  // namespace rsp::extract

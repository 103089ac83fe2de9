// Stage `integrate` with many cones (issue 4 performance; QUANTIZE_EXTRACT 4.4 form B): the
// elimination keeps every expression short, the stored arc transitions reproduce the seams, and the
// solution does not depend on how the constraints are split between elimination and the
// constrained solve (Schur complement / KKT).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "stages/cut/cut_graph.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/integrate/integrate.h"

namespace rsp::stages {
namespace {

struct RandomFieldCase {
  core::Mesh mesh;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  FrameField field;
  std::vector<char> constrained;
  CutGraph cut;
  std::vector<double> u, v, theta;
  // Random cross field (many cones) unless `axis_field` (x axis; for planar meshes with aligned
  // boundaries).
  RandomFieldCase(core::Mesh m, unsigned seed, bool axis_field = false)
      : mesh(std::move(m)), topo(mesh.triangles, mesh.num_vertices()) {
    geom = core::compute_geometry(mesh, topo);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI);
    std::vector<double> xi(topo.num_faces());
    for (int f = 0; f < topo.num_faces(); ++f)
      xi[f] = axis_field ? geom.angle_in_face(f, core::Vec3::UnitX()) : angle(rng);
    constrained.assign(topo.num_edges(), 0);
    if (axis_field)
      for (int e = 0; e < topo.num_edges(); ++e) constrained[e] = topo.is_boundary_edge(e);
    field = build_reference_frame(topo, geom, xi, constrained, 0);
    cut = build_cut_graph(topo, field);
    u.assign(topo.num_vertices(), 0.0);
    v.assign(topo.num_vertices(), 0.0);
    theta.assign(topo.num_faces(), 0.0);
  }
  Parameterization integrate(const IntegrateOptions& opt = {}) const {
    return integrate_parameterization(topo, geom, field, constrained, cut, u, v, theta, opt);
  }
};

Eigen::Vector2d rotate(int q, const Eigen::Vector2d& p) {
  switch (((q % 4) + 4) % 4) {
    case 0: return p;
    case 1: return {-p.y(), p.x()};
    case 2: return -p;
    default: return {p.y(), -p.x()};
  }
}

// Every cut halfedge h: both corners of its edge satisfy uv(face twin) = R(rot_h) uv(face h) + t_h,
// and per arc the same with arc_rotation / arc_translation. Returns the max violation / extent.
double transition_violation(const RandomFieldCase& s, const Parameterization& p) {
  double worst = 0;
  for (int h = 0; h < s.topo.num_halfedges(); ++h) {
    const int t = s.topo.twin(h);
    if (t < 0 || !s.cut.edge_cut[s.topo.edge(h)]) continue;
    const int r = p.halfedge_rotation[h];
    const Eigen::Vector2d& tr = p.halfedge_translation[h];
    // from(h): corner h in face(h), corner next(t) in face(t); to(h): next(h) and t.
    const Eigen::Vector2d d0 = p.corner_uv[core::HalfedgeMesh::next(t)] - rotate(r, p.corner_uv[h]) - tr;
    const Eigen::Vector2d d1 = p.corner_uv[t] - rotate(r, p.corner_uv[core::HalfedgeMesh::next(h)]) - tr;
    worst = std::max({worst, d0.cwiseAbs().maxCoeff(), d1.cwiseAbs().maxCoeff()});
  }
  for (size_t a = 0; a < s.cut.arcs.size(); ++a)
    for (int hl : s.cut.arcs[a].halfedges) {
      EXPECT_EQ(p.halfedge_rotation[hl], p.arc_rotation[a]);
      EXPECT_EQ((p.halfedge_translation[hl] - p.arc_translation[a]).cwiseAbs().maxCoeff(), 0.0);
    }
  return worst / p.uv_extent;
}

TEST(IntegrateManyCones, RandomFieldOnSphereIsExactWithShortExpressions) {
  RandomFieldCase s(core::make_icosphere(3), 11);
  const int cones = static_cast<int>(s.field.cones.size());
  ASSERT_GE(cones, 150) << "the random field should have many cones";
  ASSERT_TRUE(check_cut_graph(s.topo, s.field, s.cut).ok());
  const Parameterization p = s.integrate();
  const int nvar = 2 * s.cut.num_copies() + 2 * static_cast<int>(s.cut.arcs.size());
  std::printf("  icosphere(3) random field: %d cones, %zu arcs, %d vars, T nnz %ld (max row %d), M nnz %ld, "
              "deferred %d, seam %.1e, translation %.1e\n",
              cones, s.cut.arcs.size(), nvar, p.reduction_nonzeros, p.max_expression_terms, p.reduced_nonzeros,
              p.num_deferred_rows, p.seam_residual, p.translation_residual);
  EXPECT_LE(p.seam_residual, 1e-12);
  EXPECT_LE(p.translation_residual, 1e-12);
  EXPECT_LE(transition_violation(s, p), 1e-12);
  // No chains through the cut tree: bounded expressions, T about as sparse as the identity.
  EXPECT_LE(p.max_expression_terms, 64);
  EXPECT_LE(p.reduction_nonzeros, 4L * nvar);
  EXPECT_EQ(static_cast<int>(p.arc_translation.size()), static_cast<int>(s.cut.arcs.size()));
  EXPECT_EQ(static_cast<int>(p.halfedge_translation.size()), s.topo.num_halfedges());
  // Translations are not trivial (cones make the arcs move): some |t| is of the order of the extent.
  double tmax = 0;
  for (const auto& t : p.arc_translation) tmax = std::max(tmax, t.norm());
  EXPECT_GT(tmax, 1e-3 * p.uv_extent);
}

// Same QP, four ways: default split, everything over 1 term deferred to the Schur complement, the
// same through the KKT, everything eliminated. The corner uv agree to round-off.
void expect_strategy_independent(const RandomFieldCase& s, const char* what) {
  SCOPED_TRACE(what);
  IntegrateOptions def;
  IntegrateOptions schur;
  schur.fill_limit = schur.retry_fill_limit = core::FillLimit{0, 0};
  schur.schur_max_rows = 1 << 30;
  IntegrateOptions kkt = schur;
  kkt.schur_max_rows = 0;
  IntegrateOptions elim;
  elim.fill_limit = elim.retry_fill_limit = core::FillLimit{1 << 30, 1L << 40};
  const Parameterization p0 = s.integrate(def), p1 = s.integrate(schur), p2 = s.integrate(kkt),
                         p3 = s.integrate(elim);
  EXPECT_GT(p1.num_deferred_rows, 0);
  EXPECT_EQ(p1.num_deferred_rows, p2.num_deferred_rows);
  EXPECT_EQ(p3.num_deferred_rows, 0);
  for (const Parameterization* p : {&p0, &p1, &p2, &p3}) {
    EXPECT_LE(p->seam_residual, 1e-12);
    EXPECT_LE(p->translation_residual, 1e-12);
    EXPECT_LE(p->alignment_residual, 1e-12);
    EXPECT_LE(transition_violation(s, *p), 1e-12);
    double diff = 0;
    for (size_t c = 0; c < p0.corner_uv.size(); ++c)
      diff = std::max(diff, (p->corner_uv[c] - p0.corner_uv[c]).cwiseAbs().maxCoeff());
    EXPECT_LE(diff, 1e-9 * p0.uv_extent);
  }
  std::printf("  %s: deferred rows default %d, forced %d (Schur %d refinement steps, KKT %d)\n", what,
              p0.num_deferred_rows, p1.num_deferred_rows, p1.num_refinement_steps, p2.num_refinement_steps);
}

TEST(IntegrateManyCones, SolutionDoesNotDependOnTheEliminationSplit) {
  expect_strategy_independent(RandomFieldCase(core::make_icosphere(2), 5), "icosphere(2) random field");
  expect_strategy_independent(RandomFieldCase(core::make_torus(16, 8), 3), "torus random field");
  // Planar grid, x-axis field, boundary edges aligned: alignment rows and a feature loop closure.
  expect_strategy_independent(RandomFieldCase(core::make_grid(10, 10, 1.0, 1.0, 0.1), 1, true),
                              "grid aligned boundary");
}

}  // namespace
}  // namespace rsp::stages

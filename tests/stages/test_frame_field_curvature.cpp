// frame_field `curvature` mode: Cohen-Steiner & Morvan principal directions, curvature-dependent
// diffusion, hard alignment, and the target aspect ratio v0 (paper 6.4.2).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "stages/features/features.h"
#include "stages/frame_field/cross_field.h"
#include "stages/frame_field/curvature_field.h"
#include "stages/frame_field/frame_field_stage.h"

namespace rsp::stages {
namespace {

// |angle between the cross at face-basis angle xi and the face-basis angle a|, mod pi/2, in [0, pi/4].
double cross_deviation(double xi, double a) {
  const double q = M_PI / 2;
  double d = std::fmod(xi - a, q);
  if (d < 0) d += q;
  return std::min(d, q - d);
}

core::Vec3 centroid(const core::Mesh& m, int f) {
  return (m.vertices.row(m.triangles(f, 0)) + m.vertices.row(m.triangles(f, 1)) + m.vertices.row(m.triangles(f, 2)))
             .transpose() / 3.0;
}

FeatureMesh no_features(const core::Mesh& m) {
  FeaturesOptions fo;
  fo.sharp_angle_deg = 180.0;
  return detect_features(m, fo);
}

FrameFieldOptions curvature_options(bool align) {
  FrameFieldOptions o;
  o.mode = FrameFieldMode::curvature;
  o.align_to_features = align;
  return o;
}

TEST(FrameFieldCurvature, CylinderFieldFollowsAxisAndCircumference) {
  const core::Mesh cyl = core::make_open_cylinder(32, 12, 2.0);
  for (bool align : {false, true}) {
    const FeatureMesh fm = no_features(cyl);  // the boundary loops are still constrained
    FrameFieldReport rep;
    const FrameField ff = compute_frame_field(fm, curvature_options(align), &rep);
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
    double worst = 0.0;
    for (int f = 0; f < topo.num_faces(); ++f)
      worst = std::max(worst, cross_deviation(ff.face_angle[f], geom.angle_in_face(f, core::Vec3::UnitZ())));
    // The CSM tensor of this cylinder is exactly axial (only the vertical edges bend).
    EXPECT_LT(worst, 1e-9) << "align " << align;
    EXPECT_TRUE(ff.cones.empty());
    EXPECT_NEAR(rep.index_sum, 0.0, 1e-12);
    EXPECT_GT(rep.mean_anisotropy, 0.9);
    if (align) {
      EXPECT_LT(rep.max_alignment_error, 1e-12);
      EXPECT_EQ(rep.num_fixed_faces, 2 * 32);
    }
  }
}

TEST(FrameFieldCurvature, CylinderAspectTargetIsClampedAndSignedAlongX1) {
  const FeatureMesh fm = no_features(core::make_open_cylinder(32, 12, 2.0));
  FrameFieldOptions opt = curvature_options(true);
  FrameFieldReport rep;
  const FrameField ff = compute_frame_field(fm, opt, &rep);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  ASSERT_EQ(static_cast<int>(ff.vertex_curvature_aspect.size()), topo.num_vertices());
  const double clamp = 0.5 * std::log(opt.max_curvature_aspect);  // k_min = 0: r is clamped
  EXPECT_NEAR(rep.max_abs_curvature_aspect, clamp, 1e-12);
  int checked = 0;
  for (int v = 0; v < topo.num_vertices(); ++v) {
    EXPECT_NEAR(std::abs(ff.vertex_curvature_aspect[v]), clamp, 1e-12) << "vertex " << v;
    // Sign: s_c v0 > 0 exactly where X1 of the face runs around the circumference (k_max direction).
    for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c) {
      const int f = *c / 3;
      const core::Vec3 p = centroid(fm.mesh, f);
      const core::Vec3 around = core::Vec3(-p.y(), p.x(), 0.0).normalized();
      const double along_x1 = std::cos(2.0 * (ff.face_angle[f] - geom.angle_in_face(f, around)));
      EXPECT_GT(ff.corner_sign[*c] * ff.vertex_curvature_aspect[v] * along_x1, 0.9) << "corner " << *c;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3 * topo.num_faces());
  // Without the clamp the target would be 1/2 log((k + e) / e) with k = 1 at total area 1:
  opt.max_curvature_aspect = 1e6;
  const FrameField raw = compute_frame_field(fm, opt);
  const double k = 1.0 * std::sqrt(geom.total_area);  // radius 1 (measured |v0| 2.152 vs 2.137)
  EXPECT_NEAR(std::abs(raw.vertex_curvature_aspect[5 * 32]), 0.5 * std::log((k + 0.05) / 0.05), 0.02);
  // Other modes leave the field empty.
  EXPECT_TRUE(compute_frame_field(fm, {}).vertex_curvature_aspect.empty());
}

// Triaxial ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 from a projected icosphere.
struct Ellipsoid {
  double a = 1.0, b = 0.7, c = 0.45;
  core::Mesh mesh(int levels) const {
    core::Mesh m = core::make_icosphere(levels);
    for (int v = 0; v < m.num_vertices(); ++v) {
      m.vertices(v, 0) *= a;
      m.vertices(v, 1) *= b;
      m.vertices(v, 2) *= c;
    }
    return m;
  }
  // Analytic shape operator at the surface point nearest along the ray from the origin to p:
  // S = P Hess(F) P / |grad F| with F = x^2/a^2 + ..., P the tangent projector. Returns the unit
  // principal direction of the larger |k| and the relative anisotropy |k1 - k2| / (|k1| + |k2|).
  void principal(const core::Vec3& p_in, core::Vec3& dir, double& anisotropy) const {
    const core::Vec3 q2(1 / (a * a), 1 / (b * b), 1 / (c * c));
    const core::Vec3 p = p_in / std::sqrt(p_in.cwiseProduct(p_in).dot(q2));
    const core::Vec3 g = 2.0 * p.cwiseProduct(q2);
    const core::Vec3 n = g.normalized();
    const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - n * n.transpose();
    const Eigen::Matrix3d s = proj * Eigen::Matrix3d(2.0 * q2.asDiagonal()) * proj / g.norm();
    core::Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const double s11 = t1.dot(s * t1), s12 = t1.dot(s * t2), s22 = t2.dot(s * t2);
    const double mid = 0.5 * (s11 + s22), rad = std::sqrt(0.25 * (s11 - s22) * (s11 - s22) + s12 * s12);
    const double psi = 0.5 * std::atan2(2 * s12, s11 - s22);  // eigenvector of the larger eigenvalue
    dir = std::cos(psi) * t1 + std::sin(psi) * t2;
    anisotropy = 2 * rad / (std::abs(mid + rad) + std::abs(mid - rad));
  }
};

struct DirectionError {
  double max = 0, mean = 0, p95 = 0;
  int faces = 0;
};

DirectionError ellipsoid_error(const Ellipsoid& ell, const core::Mesh& m, const std::vector<double>& xi,
                               double min_anisotropy) {
  const core::HalfedgeMesh topo(m.triangles, m.num_vertices());
  const core::Geometry geom = core::compute_geometry(m, topo);
  std::vector<double> errors;
  for (int f = 0; f < topo.num_faces(); ++f) {
    core::Vec3 dir;
    double aniso;
    ell.principal(centroid(m, f), dir, aniso);
    if (aniso < min_anisotropy) continue;
    errors.push_back(cross_deviation(xi[f], geom.angle_in_face(f, dir)));
  }
  DirectionError r;
  r.faces = static_cast<int>(errors.size());
  std::sort(errors.begin(), errors.end());
  for (double e : errors) r.mean += e / errors.size();
  r.max = errors.back();
  r.p95 = errors[static_cast<size_t>(0.95 * (errors.size() - 1))];
  return r;
}

TEST(FrameFieldCurvature, EllipsoidMatchesAnalyticPrincipalDirectionsAwayFromUmbilics) {
  const Ellipsoid ell;
  const core::Mesh m = ell.mesh(4);  // 5120 faces
  const FeatureMesh fm = no_features(m);
  ASSERT_EQ(fm.mesh.num_faces(), m.num_faces());
  FrameFieldReport rep;
  const FrameField ff = compute_frame_field(fm, curvature_options(true), &rep);
  // Faces whose analytic anisotropy is at least 0.2 (the four umbilics and their surroundings excluded).
  const DirectionError smoothed = ellipsoid_error(ell, m, ff.face_angle, 0.2);
  EXPECT_GT(smoothed.faces, m.num_faces() / 2);
  // Measured: mean 0.0034, p95 0.011, max 0.026 rad over 4716 faces (raw CSM: 0.013 / 0.046 / 0.073).
  EXPECT_LT(smoothed.mean, 0.01);
  EXPECT_LT(smoothed.p95, 0.03);
  EXPECT_LT(smoothed.max, 0.08);
  // The raw CSM directions (no diffusion) are noisier than the diffused ones but already close.
  FrameFieldOptions raw_opt = curvature_options(true);
  raw_opt.curvature_diffusion_time = 0.0;
  const FrameField raw = compute_frame_field(fm, raw_opt);
  const DirectionError unsmoothed = ellipsoid_error(ell, m, raw.face_angle, 0.2);
  EXPECT_LT(unsmoothed.mean, 0.03);
  EXPECT_LE(smoothed.mean, unsmoothed.mean);
  // Poincare-Hopf and the four umbilics: index sum 2, cones only near umbilics.
  EXPECT_NEAR(rep.index_sum, 2.0, 1e-9);
  for (int v : ff.cones) {
    core::Vec3 dir;
    double aniso;
    ell.principal(fm.mesh.vertices.row(v).transpose(), dir, aniso);
    EXPECT_LT(aniso, 0.2) << "cone at vertex " << v << " away from the umbilics";
  }
  // |v0| at the three axis points against 1/2 log r of the analytic curvatures there
  // ((0,0,c): k = c/a^2, c/b^2; (a,0,0): a/b^2, a/c^2; (0,b,0): b/a^2, b/c^2), same regulariser.
  ASSERT_EQ(static_cast<int>(ff.vertex_curvature_aspect.size()), fm.mesh.num_vertices());
  const double sqrt_area = std::sqrt(core::compute_geometry(fm.mesh, core::HalfedgeMesh(fm.mesh.triangles,
                                                            fm.mesh.num_vertices())).total_area);
  auto v0 = [&](double k1, double k2) {
    return 0.5 * std::log((std::max(k1, k2) * sqrt_area + 0.05) / (std::min(k1, k2) * sqrt_area + 0.05));
  };
  const double a = ell.a, b = ell.b, c = ell.c;
  const struct { core::Vec3 p; double expected; } poles[] = {
      {{0, 0, 1}, v0(c / (a * a), c / (b * b))}, {{1, 0, 0}, v0(a / (b * b), a / (c * c))},
      {{0, 1, 0}, v0(b / (a * a), b / (c * c))}};
  for (const auto& pole : poles) {
    int best = 0;
    for (int v = 0; v < fm.mesh.num_vertices(); ++v)
      if (fm.mesh.vertices.row(v).dot(pole.p) > fm.mesh.vertices.row(best).dot(pole.p)) best = v;
    std::cerr << "  pole " << pole.p.transpose() << ": |v0| " << std::abs(ff.vertex_curvature_aspect[best])
              << " analytic " << pole.expected << "\n";
    // Measured within 0.2 %.
    EXPECT_NEAR(std::abs(ff.vertex_curvature_aspect[best]), pole.expected, 0.02 * pole.expected);
  }
  std::cerr << "  ellipsoid direction error (rad): smoothed mean " << smoothed.mean << " p95 " << smoothed.p95
            << " max " << smoothed.max << " over " << smoothed.faces << " faces; raw mean " << unsmoothed.mean
            << " p95 " << unsmoothed.p95 << " max " << unsmoothed.max << "\n";
}

TEST(FrameFieldCurvature, SharpCubeKeepsHardAlignment) {
  const FeatureMesh fm = detect_features(core::make_cube(4), {});
  FrameFieldReport rep;
  const FrameField ff = compute_frame_field(fm, curvature_options(true), &rep);
  EXPECT_LT(rep.max_alignment_error, 1e-12);
  EXPECT_EQ(ff.cones.size(), 8u);
  EXPECT_NEAR(rep.index_sum, 2.0, 1e-9);
}

TEST(FrameFieldCurvature, RejectsBadOptions) {
  const FeatureMesh fm = no_features(core::make_icosphere(1));
  FrameFieldOptions opt = curvature_options(true);
  opt.max_curvature_aspect = 0.5;
  EXPECT_THROW(compute_frame_field(fm, opt), core::Error);
  opt = curvature_options(true);
  opt.cones = {{0, 1}};
  try {
    compute_frame_field(fm, opt);
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
    EXPECT_NE(std::string(e.what()).find("only used by mode 'prescribed_cones'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::stages

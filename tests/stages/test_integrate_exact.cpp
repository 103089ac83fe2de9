// Stage `integrate` on exact (u, v, theta) of analytic rectangular maps (prototype
// test_consistency.py, RSP_MATH 6.4): seamless Poisson recovers the map with O(h^2) edge error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <tuple>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/cut/cut_graph.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/integrate/integrate.h"
#include "stages/integrate/param_report.h"
#include "tests/support/mesh_generators.h"

namespace rsp::stages {
namespace {

using core::Vec3;
using Eigen::Vector2d;

Vector2d rot(int k, const Vector2d& p) {
  const int m = ((k % 4) + 4) % 4;
  if (m == 0) return p;
  if (m == 1) return {-p.y(), p.x()};
  if (m == 2) return -p;
  return {p.y(), -p.x()};
}

Vec3 circumcenter(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double a2 = (b - c).squaredNorm(), b2 = (c - a).squaredNorm(), c2 = (a - b).squaredNorm();
  const double wa = a2 * (b2 + c2 - a2), wb = b2 * (c2 + a2 - b2), wc = c2 * (a2 + b2 - c2);
  return (wa * a + wb * b + wc * c) / (wa + wb + wc);
}

// ---- cube corner (prototype meshes.cube_corner_mesh): faces x = 1, y = 1, z = 1 of [0,1]^3.
struct CubeCorner {
  core::Mesh mesh;
  std::vector<int> chart;  // per face: 0 (x = 1, chart (y, z)), 1 (y = 1, (z, x)), 2 (z = 1, (x, y))
};

Vec3 embed(int f, double s, double t) {
  if (f == 0) return {1.0, s, t};
  if (f == 1) return {t, 1.0, s};
  return {s, t, 1.0};
}
Vector2d chart_coords(int f, const Vec3& p) {
  if (f == 0) return {p.y(), p.z()};
  if (f == 1) return {p.z(), p.x()};
  return {p.x(), p.y()};
}

CubeCorner make_cube_corner(int n, double warp = 0.06) {
  CubeCorner out;
  std::map<std::tuple<long, long, long>, int> ids;
  std::vector<Vec3> pts;
  std::vector<Eigen::Vector3i> tris;
  auto vid = [&](const Vec3& p) {
    const auto key = std::make_tuple(std::lround(p.x() * 1e9), std::lround(p.y() * 1e9), std::lround(p.z() * 1e9));
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    ids[key] = static_cast<int>(pts.size());
    pts.push_back(p);
    return static_cast<int>(pts.size()) - 1;
  };
  for (int f = 0; f < 3; ++f) {
    std::vector<int> g((n + 1) * (n + 1));
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b) {
        const double s0 = double(a) / n, t0 = double(b) / n;
        const double s = s0 + warp * std::sin(M_PI * s0) * std::sin(2 * M_PI * t0);
        const double t = t0 + warp * std::sin(2 * M_PI * s0) * std::sin(M_PI * t0);
        g[a * (n + 1) + b] = vid(embed(f, s, t));
      }
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const int p00 = g[a * (n + 1) + b], p10 = g[(a + 1) * (n + 1) + b];
        const int p01 = g[a * (n + 1) + b + 1], p11 = g[(a + 1) * (n + 1) + b + 1];
        if ((a + b) % 2 == 0) {
          tris.emplace_back(p00, p10, p11);
          tris.emplace_back(p00, p11, p01);
        } else {
          tris.emplace_back(p00, p10, p01);
          tris.emplace_back(p10, p11, p01);
        }
        out.chart.push_back(f);
        out.chart.push_back(f);
      }
  }
  out.mesh.vertices.resize(static_cast<int>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) out.mesh.vertices.row(static_cast<int>(i)) = pts[i].transpose();
  out.mesh.triangles.resize(static_cast<int>(tris.size()), 3);
  for (size_t i = 0; i < tris.size(); ++i) out.mesh.triangles.row(static_cast<int>(i)) = tris[i].transpose();
  return out;
}

struct Result {
  double h = 0, rel_edge_error = 0, nonorth_mean = 0, seam = 0, align = 0;
  int flips = 0, cones = 0, cut_edges = 0;
  ParamReport report;
};

// G(s) = s + 0.3 s^2 per chart axis: a = G'(s1), b = G'(s2) (prototype cube()).
Result run_cube_corner(int n, bool align) {
  const CubeCorner cc = make_cube_corner(n);
  const core::Mesh& mesh = cc.mesh;
  core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(mesh, topo);
  const int nf = topo.num_faces(), nv = topo.num_vertices();
  auto dG = [](double s) { return 1.0 + 0.6 * s; };
  auto G = [](double s) { return s + 0.3 * s * s; };
  std::vector<double> u(nv, 0.0), xi(nf), psi(nf);
  for (int f = 0; f < nf; ++f) {
    const Vec3 p0 = mesh.vertices.row(mesh.triangles(f, 0)), p1 = mesh.vertices.row(mesh.triangles(f, 1)),
               p2 = mesh.vertices.row(mesh.triangles(f, 2));
    const Vec3 c = circumcenter(p0, p1, p2);
    psi[f] = 0.25 * std::sin(3 * c.x() + 2 * c.y() + c.z());
    const Vec3 axis1 = embed(cc.chart[f], 1, 0) - embed(cc.chart[f], 0, 0);
    xi[f] = geom.angle_in_face(f, axis1) + psi[f];
    for (int k = 0; k < 3; ++k) {
      const Vector2d st = chart_coords(cc.chart[f], mesh.vertices.row(mesh.triangles(f, k)));
      u[mesh.triangles(f, k)] = 0.5 * std::log(dG(st.x()) * dG(st.y()));
    }
  }
  std::vector<char> bnd(topo.num_edges(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) bnd[e] = topo.is_boundary_edge(e);
  const FrameField field = build_reference_frame(topo, geom, xi, align ? bnd : std::vector<char>{}, 0);
  std::vector<double> theta(nf);
  std::vector<int> label(nf);
  for (int f = 0; f < nf; ++f) {
    theta[f] = -psi[f];
    label[f] = static_cast<int>(std::lround((field.face_angle[f] - xi[f]) / (M_PI / 2)));
  }
  // v per vertex from the corner values of the labelled charts: s_c v_i = v_lab(corner).
  std::vector<double> v(nv, 0.0);
  for (int i = 0; i < nv; ++i) {
    const int c = *topo.vertex_corners_begin(i), f = c / 3;
    const Vector2d st = chart_coords(cc.chart[f], mesh.vertices.row(i));
    const double vlab = ((label[f] % 2) ? -1.0 : 1.0) * 0.5 * std::log(dG(st.x()) / dG(st.y()));
    v[i] = vlab * field.corner_sign[c];
  }
  const CutGraph cut = build_cut_graph(topo, field);
  EXPECT_TRUE(check_cut_graph(topo, field, cut).ok());
  const Parameterization p = integrate_parameterization(topo, geom, field, bnd, cut, u, v, theta,
                                                        IntegrateOptions{align, 1e-5, true});
  Result r;
  double num = 0, den = 0, hsum = 0;
  for (int h = 0; h < topo.num_halfedges(); ++h) {
    const int f = h / 3;
    const Vector2d a = chart_coords(cc.chart[f], mesh.vertices.row(topo.from(h)));
    const Vector2d b = chart_coords(cc.chart[f], mesh.vertices.row(topo.to(h)));
    const Vector2d exact = rot(-label[f], Vector2d(G(b.x()) - G(a.x()), G(b.y()) - G(a.y())));
    const Vector2d got = p.corner_uv[core::HalfedgeMesh::next(h)] - p.corner_uv[h];
    num += (got - exact).squaredNorm();
    den += exact.squaredNorm();
    hsum += geom.halfedge_length[h];
  }
  r.h = hsum / topo.num_halfedges();
  r.rel_edge_error = std::sqrt(num / den);
  r.report = compute_param_report(topo, geom, field, p, u, v, theta);
  r.nonorth_mean = r.report.nonorthogonality_mean_deg;
  r.flips = r.report.flipped_triangles + r.report.degenerate_triangles;
  r.seam = p.seam_residual;
  r.align = p.alignment_residual;
  r.cones = static_cast<int>(field.cones.size());
  r.cut_edges = cut.num_cut_edges;
  return r;
}

TEST(IntegrateExact, CubeCornerConvergesQuadraticallyAndIsSeamless) {
  std::vector<Result> rs;
  for (int n : {4, 8, 16, 32}) rs.push_back(run_cube_corner(n, false));
  for (size_t k = 0; k < rs.size(); ++k) {
    const Result& r = rs[k];
    std::printf("  cube corner h=%.4f  rel edge err %.3e  nonorth mean %.3f deg l2 %.3f max %.2f  "
                "int err %.3e  angle dev %.3f deg  flips %d  seam %.1e  cones %d  cut edges %d\n",
                r.h, r.rel_edge_error, r.nonorth_mean, r.report.nonorthogonality_l2_deg,
                r.report.nonorthogonality_max_deg, r.report.integration_error_l2, r.report.angle_deviation_l2_deg,
                r.flips, r.seam, r.cones, r.cut_edges);
    EXPECT_EQ(r.flips, 0);
    EXPECT_LE(r.seam, 1e-12);
    EXPECT_GE(r.cones, 1);     // the corner vertex (index 1/4)
    EXPECT_GT(r.cut_edges, 0); // the jump curve from the corner to the boundary
    if (k > 0) {
      EXPECT_GT(rs[k - 1].rel_edge_error / r.rel_edge_error, 3.0) << "edge error not O(h^2)";
      EXPECT_GT(rs[k - 1].nonorth_mean / r.nonorth_mean, 1.6) << "non-orthogonality not O(h)";
      EXPECT_LT(r.report.integration_error_l2, rs[k - 1].report.integration_error_l2);
    }
  }
  EXPECT_LT(rs.back().rel_edge_error, 2e-4);
}

TEST(IntegrateExact, CubeCornerWithBoundaryAlignment) {
  const Result r = run_cube_corner(16, true);
  const Result free_bnd = run_cube_corner(16, false);
  std::printf("  aligned: rel edge err %.3e (free %.3e), align residual %.1e, seam %.1e\n", r.rel_edge_error,
              free_bnd.rel_edge_error, r.align, r.seam);
  EXPECT_LE(r.align, 1e-13);
  EXPECT_LE(r.seam, 1e-12);
  EXPECT_EQ(r.flips, 0);
  EXPECT_LT(r.rel_edge_error, 3.0 * free_bnd.rel_edge_error);  // exact data is aligned already
}

// Planar sector map f = (atan2(y, x), -r^3/3), a = 1/r, b = r^2, with a smooth non-constant X0.
struct PlanarResult {
  double h, rel_edge_error, pos_error;
  int flips;
};
PlanarResult run_planar(int n) {
  core::Mesh mesh = core::make_grid(n, n, 1.0, 1.0, 0.0);
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    mesh.vertices(i, 0) += 1.0;
    mesh.vertices(i, 1) += 0.2;
  }
  core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(mesh, topo);
  const int nf = topo.num_faces(), nv = topo.num_vertices();
  std::vector<double> u(nv), v(nv), xi(nf), theta(nf);
  for (int i = 0; i < nv; ++i) {
    const double r = std::hypot(mesh.vertices(i, 0), mesh.vertices(i, 1));
    u[i] = 0.5 * std::log(r);
    v[i] = -1.5 * std::log(r);
  }
  std::vector<double> psi1(nf);
  for (int f = 0; f < nf; ++f) {
    const Vec3 c = circumcenter(mesh.vertices.row(mesh.triangles(f, 0)), mesh.vertices.row(mesh.triangles(f, 1)),
                                mesh.vertices.row(mesh.triangles(f, 2)));
    const double gam = std::atan2(geom.face_basis_x[f].y(), geom.face_basis_x[f].x());
    psi1[f] = std::atan2(c.y(), c.x()) + M_PI / 2 - gam;  // X1 = e_phi in the face basis
    xi[f] = 0.3 * std::sin(2 * c.x()) + 0.4 * c.y() - gam;
  }
  const FrameField field = build_reference_frame(topo, geom, xi, {}, 0);
  EXPECT_TRUE(field.cones.empty());
  for (int f = 0; f < nf; ++f) theta[f] = core::wrap_angle(psi1[f] - field.face_angle[f]);
  const CutGraph cut = build_cut_graph(topo, field);
  EXPECT_EQ(cut.num_cut_edges, 0);
  const Parameterization p = integrate_parameterization(topo, geom, field, {}, cut, u, v, theta);
  auto fmap = [&](int i) {
    const double x = mesh.vertices(i, 0), y = mesh.vertices(i, 1), r = std::hypot(x, y);
    return Vector2d(std::atan2(y, x), -r * r * r / 3.0);
  };
  double num = 0, den = 0, hsum = 0;
  for (int h = 0; h < topo.num_halfedges(); ++h) {
    const Vector2d exact = fmap(topo.to(h)) - fmap(topo.from(h));
    num += (p.corner_uv[core::HalfedgeMesh::next(h)] - p.corner_uv[h] - exact).squaredNorm();
    den += exact.squaredNorm();
    hsum += geom.halfedge_length[h];
  }
  // Positions up to translation.
  Vector2d shift = Vector2d::Zero();
  for (int h = 0; h < topo.num_halfedges(); ++h) shift += fmap(topo.from(h)) - p.corner_uv[h];
  shift /= topo.num_halfedges();
  double pos = 0;
  for (int h = 0; h < topo.num_halfedges(); ++h)
    pos = std::max(pos, (p.corner_uv[h] + shift - fmap(topo.from(h))).norm());
  const ParamReport rep = compute_param_report(topo, geom, field, p, u, v, theta);
  return {hsum / topo.num_halfedges(), std::sqrt(num / den), pos, rep.flipped_triangles + rep.degenerate_triangles};
}

TEST(IntegrateExact, PlanarSectorMapConverges) {
  std::vector<PlanarResult> rs;
  for (int n : {8, 16, 32}) rs.push_back(run_planar(n));
  for (size_t k = 0; k < rs.size(); ++k) {
    std::printf("  planar h=%.4f rel edge err %.3e max position err %.3e flips %d\n", rs[k].h, rs[k].rel_edge_error,
                rs[k].pos_error, rs[k].flips);
    EXPECT_EQ(rs[k].flips, 0);
    if (k > 0) {
      EXPECT_GT(rs[k - 1].rel_edge_error / rs[k].rel_edge_error, 3.0);
      EXPECT_GT(rs[k - 1].pos_error / rs[k].pos_error, 3.0);
    }
  }
}

TEST(IntegrateExact, TwoAlignedEdgesOnOneAxisAreReportedNotSolved) {
  // Triangle 0 = (A, B, C) with C slightly above AB: its edges AC and CB both run along u.
  core::Mesh mesh;
  mesh.vertices.resize(5, 3);
  mesh.vertices << 0, 0, 0, 2, 0, 0, 1, 0.05, 0, 1, 1, 0, 1, -1, 0;
  mesh.triangles.resize(4, 3);
  mesh.triangles << 0, 1, 2, 0, 2, 3, 2, 1, 3, 0, 4, 1;
  core::HalfedgeMesh topo(mesh.triangles, 5);
  const core::Geometry geom = core::compute_geometry(mesh, topo);
  std::vector<char> constrained(topo.num_edges(), 0);
  const int e_ac = topo.edge(2), e_cb = topo.edge(1);  // halfedges 3*0+2 (C->A) and 3*0+1 (B->C)
  constrained[e_ac] = constrained[e_cb] = 1;
  std::vector<double> xi(4);
  for (int f = 0; f < 4; ++f) xi[f] = geom.angle_in_face(f, Vec3::UnitX());
  const FrameField field = build_reference_frame(topo, geom, xi, constrained, 0);
  const CutGraph cut = build_cut_graph(topo, field);
  const std::vector<double> zv(5, 0.0), zf(4, 0.0);
  try {
    integrate_parameterization(topo, geom, field, constrained, cut, zv, zv, zf);
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("face 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::to_string(e_ac)), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::to_string(e_cb)), std::string::npos) << msg;
  }
  // Forced through, the exact predicate sees the collapsed triangle.
  IntegrateOptions opt;
  opt.reject_forced_degenerate = false;
  const Parameterization p = integrate_parameterization(topo, geom, field, constrained, cut, zv, zv, zf, opt);
  const std::vector<int> o = uv_orientations(p, 4);
  EXPECT_EQ(o[0], 0);
  EXPECT_EQ(o[1], 1);
  EXPECT_EQ(compute_param_report(topo, geom, field, p, zv, zv, zf).degenerate_triangles, 1);
}

TEST(IntegrateExact, ObjHasOneTexcoordPerCornerAndFeatureLines) {
  const CubeCorner cc = make_cube_corner(3);
  core::HalfedgeMesh topo(cc.mesh.triangles, cc.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(cc.mesh, topo);
  std::vector<double> xi(topo.num_faces());
  for (int f = 0; f < topo.num_faces(); ++f)
    xi[f] = geom.angle_in_face(f, embed(cc.chart[f], 1, 0) - embed(cc.chart[f], 0, 0));
  std::vector<char> bnd(topo.num_edges(), 0);
  int nb = 0;
  for (int e = 0; e < topo.num_edges(); ++e) nb += bnd[e] = topo.is_boundary_edge(e);
  const FrameField field = build_reference_frame(topo, geom, xi, bnd, 0);
  const CutGraph cut = build_cut_graph(topo, field);
  const Parameterization p = integrate_parameterization(topo, geom, field, bnd, cut,
                                                        std::vector<double>(topo.num_vertices(), 0.0),
                                                        std::vector<double>(topo.num_vertices(), 0.0),
                                                        std::vector<double>(topo.num_faces(), 0.0));
  EXPECT_LE(p.alignment_residual, 1e-14);
  const std::string path = ::testing::TempDir() + "/param.obj";
  write_parameterization_obj(path, cc.mesh, topo, p, bnd);
  std::ifstream in(path);
  int vt = 0, f = 0, l = 0;
  std::string line;
  while (std::getline(in, line)) {
    vt += line.rfind("vt ", 0) == 0;
    f += line.rfind("f ", 0) == 0;
    l += line.rfind("l ", 0) == 0;
  }
  EXPECT_EQ(vt, 3 * topo.num_faces());
  EXPECT_EQ(f, topo.num_faces());
  EXPECT_EQ(l, nb);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace rsp::stages

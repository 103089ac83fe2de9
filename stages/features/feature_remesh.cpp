#include "stages/features/feature_remesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/halfedge.h"
#include "stages/features/feature_curve_putback.h"

namespace rsp::stages {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
using VI = SurfaceMesh::Vertex_index;
using EI = SurfaceMesh::Edge_index;
namespace PMP = CGAL::Polygon_mesh_processing;

double corner_angle(const core::Vec3& p, const core::Vec3& q, const core::Vec3& r) {
  const core::Vec3 a = q - p, b = r - p;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

SurfaceMesh to_surface_mesh(const core::Mesh& mesh) {
  SurfaceMesh sm;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    sm.add_vertex(K::Point_3(mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2)));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto face = sm.add_face(VI(mesh.triangles(f, 0)), VI(mesh.triangles(f, 1)), VI(mesh.triangles(f, 2)));
    if (face == SurfaceMesh::null_face())
      throw core::Error(core::ErrorCode::internal, "features.remesh: face " + std::to_string(f) +
                                                      " cannot be added (non-manifold mesh)");
  }
  return sm;
}

int euler_characteristic(const core::Mesh& mesh) {
  return core::HalfedgeMesh(mesh.triangles, mesh.num_vertices()).euler_characteristic();
}

// Vertices and face centroids of `from` (the points a surface distance is sampled at).
std::vector<K::Point_3> sample_points(const SurfaceMesh& from) {
  std::vector<K::Point_3> pts;
  for (VI v : from.vertices()) pts.push_back(from.point(v));
  for (auto f : from.faces()) {
    std::vector<K::Point_3> c;
    for (VI v : CGAL::vertices_around_face(from.halfedge(f), from)) c.push_back(from.point(v));
    pts.push_back(CGAL::centroid(c[0], c[1], c[2]));
  }
  return pts;
}

}  // namespace

double sliver_fraction(const core::Mesh& mesh, double min_angle_deg) {
  if (mesh.num_faces() == 0) return 0.0;
  const double limit = min_angle_deg * M_PI / 180.0;
  int count = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const core::Vec3 p = mesh.vertices.row(mesh.triangles(f, 0)).transpose();
    const core::Vec3 q = mesh.vertices.row(mesh.triangles(f, 1)).transpose();
    const core::Vec3 r = mesh.vertices.row(mesh.triangles(f, 2)).transpose();
    const double m = std::min({corner_angle(p, q, r), corner_angle(q, r, p), corner_angle(r, p, q)});
    count += m < limit;
  }
  return double(count) / mesh.num_faces();
}

RemeshResult remesh_keeping_constraints(const core::Mesh& mesh, const std::vector<std::array<int, 2>>& constrained_edges,
                                        const std::vector<int>& fixed_vertices, int target_faces, int iterations,
                                        double putback_max_turn_deg) {
  SurfaceMesh sm = to_surface_mesh(mesh);
  const SurfaceMesh input = sm;
  auto is_constrained = sm.add_property_map<EI, bool>("e:constrained", false).first;
  auto is_fixed = sm.add_property_map<VI, bool>("v:fixed", false).first;
  std::vector<EI> constrained;
  for (const auto& ab : constrained_edges) {
    const auto h = sm.halfedge(VI(ab[0]), VI(ab[1]));
    if (h == SurfaceMesh::null_halfedge())
      throw core::Error(core::ErrorCode::internal, "features.remesh: constrained pair (" + std::to_string(ab[0]) +
                                                      ", " + std::to_string(ab[1]) + ") is not an edge");
    is_constrained[sm.edge(h)] = true;
    constrained.push_back(sm.edge(h));
  }
  for (EI e : sm.edges())
    if (sm.is_border(e) && !is_constrained[e]) {
      is_constrained[e] = true;
      constrained.push_back(e);
    }
  for (int v : fixed_vertices) is_fixed[VI(v)] = true;
  auto input_id = sm.add_property_map<VI, int>("v:input_id", -1).first;  // -1: created by the remesher
  for (VI v : sm.vertices()) input_id[v] = int(v);
  // The input's constraint polylines, for the put-back after remeshing.
  const detail::InputChains chains = detail::record_input_chains(sm, constrained, is_constrained, is_fixed, input_id);

  const double area = PMP::area(sm);
  const double h = std::sqrt(4.0 * area / (std::sqrt(3.0) * std::max(1, target_faces)));  // equilateral triangles
  // Long constrained edges first (CGAL's advice for constrained remeshing); free edges are left to the remesher.
  PMP::split_long_edges(constrained, 4.0 / 3.0 * h, sm, CGAL::parameters::edge_is_constrained_map(is_constrained));
  PMP::isotropic_remeshing(faces(sm), h, sm,
                           CGAL::parameters::number_of_iterations(iterations)
                               .edge_is_constrained_map(is_constrained)
                               .vertex_is_constrained_map(is_fixed)
                               .protect_constraints(false)
                               .relax_constraints(true));
  sm.collect_garbage();
  RemeshResult out;
  const detail::PutbackCounts put_back =
      detail::put_back_onto_input_chains(sm, is_constrained, is_fixed, input_id, chains, 0.5 * h, putback_max_turn_deg);
  out.vertices_off_curves = put_back.off_curves;
  out.vertices_on_coarse_curves = put_back.on_coarse_curves;

  out.mesh.vertices.resize(int(sm.number_of_vertices()), 3);
  for (VI v : sm.vertices()) {
    const auto& p = sm.point(v);
    out.mesh.vertices.row(int(v)) << p.x(), p.y(), p.z();
  }
  out.mesh.triangles.resize(int(sm.number_of_faces()), 3);
  int f = 0;
  for (auto face : sm.faces()) {
    int k = 0;
    for (VI v : CGAL::vertices_around_face(sm.halfedge(face), sm)) out.mesh.triangles(f, k++) = int(v);
    ++f;
  }
  for (EI e : sm.edges())
    if (is_constrained[e] && !sm.is_border(e)) {
      const int a = int(sm.vertex(e, 0)), b = int(sm.vertex(e, 1));
      out.constrained_edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(out.constrained_edges.begin(), out.constrained_edges.end());
  const int chi_in = euler_characteristic(mesh), chi_out = euler_characteristic(out.mesh);
  if (chi_out != chi_in) {
    std::ostringstream os;
    os << "features.remesh changed the Euler characteristic (" << chi_in << " -> " << chi_out << ")";
    throw core::Error(core::ErrorCode::internal, os.str());
  }
  const double diag = (mesh.vertices.colwise().maxCoeff() - mesh.vertices.colwise().minCoeff()).norm();
  const double d_out = PMP::max_distance_to_triangle_mesh<CGAL::Sequential_tag>(sample_points(sm), input);
  const double d_in = PMP::max_distance_to_triangle_mesh<CGAL::Sequential_tag>(sample_points(input), sm);
  out.max_distance = diag > 0 ? std::max(d_out, d_in) / diag : 0.0;
  return out;
}

}  // namespace rsp::stages

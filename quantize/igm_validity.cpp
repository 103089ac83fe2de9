#include "quantize/igm_validity.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/exact_predicates.h"
#include "quantize/grid_math.h"

namespace rsp::quantize {
namespace {

bool is_integer(double x) { return std::isfinite(x) && std::floor(x) == x; }

double corner_angle_uv(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d u = a - p, w = b - p;
  return std::atan2(std::abs(u.x() * w.y() - u.y() * w.x()), u.dot(w));
}

}  // namespace

std::string IgmValidity::summary() const {
  std::ostringstream os;
  os << (valid ? "valid" : "INVALID") << " IGM: inexact_transitions=" << num_inexact_transitions
     << " bad_rotations=" << num_bad_rotations << " non_integer_cones=" << num_non_integer_cones
     << " unaligned_features=" << num_unaligned_features
     << " non_integer_features=" << num_non_integer_features
     << " non_positive_faces=" << num_non_positive_faces << " (negative " << num_negative_faces
     << ", collinear " << num_collinear_faces << ", coincident " << num_coincident_faces
     << ") bad_angle_sums=" << num_bad_angle_sums << " uv_area=" << uv_area;
  for (const auto& m : messages) os << "\n  " << m;
  return os.str();
}

IgmValidity check_integer_grid_map(const IntegerGridMap& igm, double tolerance_area, bool accept_collinear) {
  IgmValidity r;
  const int nf = igm.mesh.num_faces(), nv = igm.mesh.num_vertices();
  if (static_cast<int>(igm.corner_uv.size()) != 3 * nf)
    throw core::Error(core::ErrorCode::internal, "IGM corner_uv has " +
                                                     std::to_string(igm.corner_uv.size()) +
                                                     " entries, expected 3 #F = " + std::to_string(3 * nf));
  const core::HalfedgeMesh topo(igm.mesh.triangles, nv);
  const int ne = topo.num_edges();
  if (static_cast<int>(igm.edge_transition.size()) != ne || static_cast<int>(igm.edge_feature.size()) != ne ||
      static_cast<int>(igm.vertex_index_quarters.size()) != nv)
    throw core::Error(core::ErrorCode::internal, "IGM per-edge or per-vertex array has the wrong size");
  auto note = [&](const std::string& m) {
    if (r.messages.size() < 8) r.messages.push_back(m);
  };
  const auto& uv = igm.corner_uv;

  // Transitions: both endpoints mapped exactly (2.4).
  for (int e = 0; e < ne; ++e) {
    const GridTransition& t = igm.edge_transition[e];
    if (t.rotation < 0 || t.rotation > 3) {
      ++r.num_bad_rotations;
      note("edge " + std::to_string(e) + ": rotation " + std::to_string(t.rotation));
      continue;
    }
    if (topo.is_boundary_edge(e)) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const Eigen::Vector2d tt(static_cast<double>(t.tu), static_cast<double>(t.tv));
    const Eigen::Vector2d a1 = rotate_quarters(t.rotation, uv[h0]) + tt;
    const Eigen::Vector2d b1 = rotate_quarters(t.rotation, uv[core::HalfedgeMesh::next(h0)]) + tt;
    if (a1 != uv[core::HalfedgeMesh::next(h1)] || b1 != uv[h1]) {
      ++r.num_inexact_transitions;
      std::ostringstream os;
      os << "edge " << e << ": transition (r=" << t.rotation << ", t=" << t.tu << "," << t.tv
         << ") misses by " << (a1 - uv[core::HalfedgeMesh::next(h1)]).norm() << " / " << (b1 - uv[h1]).norm();
      note(os.str());
    }
  }

  // Cones on integer points (every corner).
  for (int v = 0; v < nv; ++v) {
    if (igm.vertex_index_quarters[v] == 0) continue;
    for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c)
      if (!is_integer(uv[*c].x()) || !is_integer(uv[*c].y())) {
        ++r.num_non_integer_cones;
        std::ostringstream os;
        os << "cone vertex " << v << " at (" << uv[*c].x() << ", " << uv[*c].y() << ")";
        note(os.str());
        break;
      }
  }

  // Features and boundary on integer iso-lines (in the chart of face(h0)).
  for (int e = 0; e < ne; ++e) {
    if (!igm.edge_feature[e] && !topo.is_boundary_edge(e)) continue;
    const int h0 = topo.edge_h0(e);
    const Eigen::Vector2d& a = uv[h0];
    const Eigen::Vector2d& b = uv[core::HalfedgeMesh::next(h0)];
    const bool on_u = a.x() == b.x(), on_v = a.y() == b.y();
    if (!on_u && !on_v) {
      ++r.num_unaligned_features;
      note("feature/boundary edge " + std::to_string(e) + " is not on an iso-line");
    } else if (!((on_u && is_integer(a.x())) || (on_v && is_integer(a.y())))) {
      ++r.num_non_integer_features;
      std::ostringstream os;
      os << "feature/boundary edge " << e << " iso-value " << (on_u ? a.x() : a.y()) << " is not integer";
      note(os.str());
    }
  }

  // Orientation (exact) and area.
  std::vector<char> positive(nf, 0);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector2d &p0 = uv[3 * f], &p1 = uv[3 * f + 1], &p2 = uv[3 * f + 2];
    const int s = core::orient2d_sign(p0, p1, p2);
    if (s <= 0) {
      ++r.num_non_positive_faces;
      const bool coincident = s == 0 && (p0 == p1 || p1 == p2 || p2 == p0);
      // a collinear face at a cone is not accepted: the cone's sectors must all be open (extract
      // counts its outgoing directions there; alligator: boundary cone with a collapsed sector)
      bool at_cone = false;
      for (int c = 0; c < 3; ++c) at_cone |= igm.vertex_index_quarters[igm.mesh.triangles(f, c)] != 0;
      if (s < 0) ++r.num_negative_faces;
      if (coincident) ++r.num_coincident_faces;
      if (s == 0 && !coincident && !at_cone) {
        ++r.num_collinear_faces;
        if (accept_collinear) positive[f] = 1;  // angles 0, 0, pi enter the angle sums below
      }
      if (!(s == 0 && !coincident && !at_cone && accept_collinear))
        note("face " + std::to_string(f) +
             (s < 0 ? " is flipped" : coincident ? " is degenerate (coincident corners)" : " is degenerate (collinear)"));
    } else {
      positive[f] = 1;
    }
    const Eigen::Vector2d d1 = p1 - p0, d2 = p2 - p0;
    r.uv_area += 0.5 * (d1.x() * d2.y() - d1.y() * d2.x());
  }
  r.expected_quads = std::llround(r.uv_area);
  r.uv_area_deviation = std::abs(r.uv_area - static_cast<double>(r.expected_quads));

  // Angle sums against the cone index, where the whole star is positive.
  for (int v = 0; v < nv; ++v) {
    if (topo.is_isolated_vertex(v)) continue;
    double sum = 0.0;
    bool ok = true;
    for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c) {
      const int f = core::HalfedgeMesh::face(*c);
      if (!positive[f]) ok = false;
      sum += corner_angle_uv(uv[*c], uv[core::HalfedgeMesh::next(*c)], uv[core::HalfedgeMesh::prev(*c)]);
    }
    if (!ok) continue;
    const double expected = ((topo.is_boundary_vertex(v) ? 2 : 4) - igm.vertex_index_quarters[v]) * M_PI / 2;
    if (std::abs(sum - expected) > 1e-6) {
      ++r.num_bad_angle_sums;
      std::ostringstream os;
      os << "vertex " << v << ": uv angle sum " << sum << ", cone index expects " << expected;
      note(os.str());
    }
  }

  r.valid = r.num_inexact_transitions == 0 && r.num_bad_rotations == 0 && r.num_non_integer_cones == 0 &&
            r.num_unaligned_features == 0 && r.num_non_integer_features == 0 &&
            r.num_non_positive_faces == (accept_collinear ? r.num_collinear_faces : 0) &&
            r.num_bad_angle_sums == 0 && r.uv_area_deviation <= tolerance_area;
  if (r.uv_area_deviation > tolerance_area) {
    std::ostringstream os;
    os << "uv area " << r.uv_area << " is not an integer";
    note(os.str());
  }
  return r;
}

}  // namespace rsp::quantize

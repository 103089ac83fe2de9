#include "extract/sanitize.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "extract/exact_predicates.h"

namespace rsp::extract {
namespace {

using core::Error;
using core::ErrorCode;
using core::HalfedgeMesh;

[[noreturn]] void fail(const std::string& msg) { throw Error(ErrorCode::stage_failed, "extract: " + msg); }

std::string uv_str(const Eigen::Vector2d& p) {
  std::ostringstream os;
  os.precision(17);
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

// Iso-line constraint pulled back into the reference chart: coordinate `axis` (0 = u, 1 = v)
// must equal `value`.
struct IsoFix {
  int axis;
  double value;
};

}  // namespace

GridTransition transition_across(const quantize::IntegerGridMap& igm, const HalfedgeMesh& topo, int h) {
  const int e = topo.edge(h);
  const GridTransition& t = igm.edge_transition[e];
  return topo.edge_h0(e) == h ? t : inverse(t);
}

SanitizedMap sanitize_map(const quantize::IntegerGridMap& igm, const HalfedgeMesh& topo,
                          const SanitizeOptions& options) {
  const int nf = topo.num_faces(), nv = topo.num_vertices(), ne = topo.num_edges();
  if (static_cast<int>(igm.corner_uv.size()) != 3 * nf ||
      static_cast<int>(igm.edge_transition.size()) != ne ||
      static_cast<int>(igm.vertex_index_quarters.size()) != nv ||
      (!igm.edge_feature.empty() && static_cast<int>(igm.edge_feature.size()) != ne))
    throw Error(ErrorCode::bad_input_data,
                "extract: integer-grid map arrays do not match the mesh (corner_uv " +
                    std::to_string(igm.corner_uv.size()) + " vs 3F = " + std::to_string(3 * nf) +
                    ", edge_transition " + std::to_string(igm.edge_transition.size()) + " vs E = " +
                    std::to_string(ne) + ", vertex_index_quarters " +
                    std::to_string(igm.vertex_index_quarters.size()) + " vs V = " + std::to_string(nv) + ")");
  for (const auto& p : igm.corner_uv)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
      throw Error(ErrorCode::bad_input_data, "extract: non-finite corner uv");

  SanitizedMap out;
  out.corner_uv = igm.corner_uv;

  // 1. Transitions versus uvs (2.4): both endpoints of every interior edge.
  for (int e = 0; e < ne; ++e) {
    const GridTransition& t = igm.edge_transition[e];
    if (t.rotation < 0 || t.rotation > 3)
      throw Error(ErrorCode::bad_input_data, "extract: edge " + std::to_string(e) + " has rotation " +
                                                 std::to_string(t.rotation) + " outside 0..3");
    if (topo.is_boundary_edge(e)) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const double r0 = (apply(t, igm.corner_uv[h0]) - igm.corner_uv[HalfedgeMesh::next(h1)]).norm();
    const double r1 = (apply(t, igm.corner_uv[HalfedgeMesh::next(h0)]) - igm.corner_uv[h1]).norm();
    const double r = std::max(r0, r1);
    out.max_transition_residual = std::max(out.max_transition_residual, r);
    if (!(r <= options.transition_tolerance))
      fail("transition of edge " + std::to_string(e) + " (vertices " + std::to_string(topo.from(h0)) + ", " +
           std::to_string(topo.to(h0)) + ") does not map the uvs across it: residual " + std::to_string(r) +
           " > transition_tolerance " + std::to_string(options.transition_tolerance) +
           " (translations must be integer and match the uvs)");
  }

  auto is_feature = [&](int e) {
    return topo.is_boundary_edge(e) || (!igm.edge_feature.empty() && igm.edge_feature[e] != 0);
  };

  out.vertex_holonomy_rotation.assign(nv, 0);
  // 2. Per vertex: reference corner, snapping, truncation, cone fixed point, propagation (2.5).
  for (int v = 0; v < nv; ++v) {
    const std::vector<int> ring = topo.vertex_corners(v);
    const int k = static_cast<int>(ring.size());
    if (k == 0) continue;
    const bool boundary = topo.is_boundary_vertex(v);
    // T[i]: chart(ring[0]) -> chart(ring[i]), composed ccw through the shared edges prev(ring[i-1]).
    std::vector<GridTransition> T(k);
    for (int i = 1; i < k; ++i) {
      const int shared = HalfedgeMesh::prev(ring[i - 1]);
      RSP_ASSERT(topo.twin(shared) == ring[i], "vertex ring is not ccw through twin(prev(h))");
      T[i] = compose(transition_across(igm, topo, shared), T[i - 1]);
    }
    GridTransition holonomy;
    if (!boundary) {
      const int shared = HalfedgeMesh::prev(ring[k - 1]);
      RSP_ASSERT(topo.twin(shared) == ring[0], "interior vertex ring does not close");
      holonomy = compose(transition_across(igm, topo, shared), T[k - 1]);
      out.vertex_holonomy_rotation[v] = holonomy.rotation;
    }

    // Iso-line snapping of feature/boundary edges at v, pulled back to the reference chart.
    std::vector<IsoFix> fixes;
    for (int i = 0; i < k; ++i) {
      const int h = ring[i];
      const Eigen::Vector2d& a = igm.corner_uv[h];
      for (int side = 0; side < 2; ++side) {
        const int eh = side == 0 ? h : HalfedgeMesh::prev(h);
        if (!is_feature(topo.edge(eh))) continue;
        const Eigen::Vector2d& b = side == 0 ? igm.corner_uv[HalfedgeMesh::next(h)]
                                             : igm.corner_uv[HalfedgeMesh::prev(h)];
        for (int axis = 0; axis < 2; ++axis) {
          const double ra = std::round(a[axis]);
          if (std::abs(a[axis] - ra) <= options.snap_tolerance && std::abs(b[axis] - ra) <= options.snap_tolerance) {
            Eigen::Vector2d snapped = a;
            snapped[axis] = ra;
            // Pull back: the iso-line {x_axis = ra} of chart i is an iso-line of the reference chart.
            const GridTransition inv = inverse(T[i]);
            const Eigen::Vector2d back = apply(inv, snapped);
            const int ref_axis = (inv.rotation % 2 == 0) ? axis : 1 - axis;
            fixes.push_back({ref_axis, std::round(back[ref_axis])});
          }
        }
      }
    }

    Eigen::Vector2d ref = igm.corner_uv[ring[0]];
    for (const IsoFix& fx : fixes) {
      if (ref[fx.axis] != fx.value) ++out.num_snapped;
      ref[fx.axis] = fx.value;
    }
    // Consistent truncation: delta = 2^(ceil(log2(max_u + max_t + 1)) + 1); x <- (x + delta) - delta.
    double max_u = 0.0, max_t = 0.0;
    for (int i = 0; i < k; ++i) {
      max_u = std::max({max_u, std::abs(igm.corner_uv[ring[i]].x()), std::abs(igm.corner_uv[ring[i]].y())});
      max_t = std::max({max_t, std::abs(static_cast<double>(T[i].tu)), std::abs(static_cast<double>(T[i].tv))});
    }
    const double delta = std::ldexp(1.0, static_cast<int>(std::ceil(std::log2(max_u + max_t + 1.0))) + 1);
    for (int c = 0; c < 2; ++c) {
      volatile double x = ref[c] + delta;  // volatile: no re-association by the compiler
      ref[c] = x - delta;
    }
    if (!boundary && !is_identity(holonomy)) {
      if (holonomy.rotation == 0)
        fail("vertex " + std::to_string(v) + " has a pure-translation holonomy (" + std::to_string(holonomy.tu) +
             ", " + std::to_string(holonomy.tv) + "): the transitions around it are inconsistent");
      // Exact fixed point of x -> i^r x + t (2.5 step 3).
      const double tu = static_cast<double>(holonomy.tu), tv = static_cast<double>(holonomy.tv);
      if (holonomy.rotation == 1) ref = {(tu - tv) / 2, (tu + tv) / 2};
      if (holonomy.rotation == 2) ref = {tu / 2, tv / 2};
      if (holonomy.rotation == 3) ref = {(tu + tv) / 2, (tv - tu) / 2};
    }
    double shift = 0.0;
    for (int i = 0; i < k; ++i) {
      const Eigen::Vector2d p = apply(T[i], ref);
      shift = std::max(shift, (p - igm.corner_uv[ring[i]]).norm());
      out.corner_uv[ring[i]] = p;
    }
    out.max_corner_shift = std::max(out.max_corner_shift, shift);
    const double allowed = 2.0 * options.snap_tolerance + (k + 1) * options.transition_tolerance;
    if (!(shift <= allowed))
      fail("sanitizing vertex " + std::to_string(v) + " moves a corner uv by " + std::to_string(shift) +
           " (allowed " + std::to_string(allowed) + "); reference uv " + uv_str(igm.corner_uv[ring[0]]) +
           (boundary || is_identity(holonomy) ? std::string()
                                              : ", holonomy fixed point " + uv_str(ref)));
  }

  // 3. Exact orientation census.
  out.face_orientation.assign(nf, 0);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector2d &a = out.corner_uv[3 * f], &b = out.corner_uv[3 * f + 1], &c = out.corner_uv[3 * f + 2];
    const int o = orient2d(a, b, c);
    out.face_orientation[f] = o;
    out.uv_area += 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    if (o > 0) ++out.num_positive;
    if (o < 0 && out.num_negative++ == 0) out.first_negative = f;
    if (o == 0 && out.num_degenerate++ == 0) out.first_degenerate = f;
  }
  return out;
}

}  // namespace rsp::extract

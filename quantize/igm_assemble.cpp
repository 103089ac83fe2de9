#include "quantize/igm_assemble.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "quantize/disk_charts.h"
#include "quantize/grid_math.h"

namespace rsp::quantize {

using core::HalfedgeMesh;
using Eigen::Vector2d;

namespace {

Vector2d apply(const GridTransition& t, const Vector2d& p) {
  return rotate_quarters(t.rotation, p) + Vector2d(static_cast<double>(t.tu), static_cast<double>(t.tv));
}
Vector2d apply_inverse(const GridTransition& t, const Vector2d& p) {
  return rotate_quarters(-t.rotation, p - Vector2d(static_cast<double>(t.tu), static_cast<double>(t.tv)));
}

}  // namespace

IntegerGridMap assemble_integer_grid_map(const core::Mesh& mesh, const HalfedgeMesh& topo,
                                         const std::vector<Vector2d>& uv, const std::vector<int>& edge_rotation,
                                         const std::vector<char>& edge_feature,
                                         const std::vector<int>& quarters, double tolerance,
                                         AssembleStats* stats) {
  AssembleStats st;
  IntegerGridMap igm;
  igm.mesh = mesh;
  igm.edge_feature = edge_feature;
  igm.vertex_index_quarters = quarters;
  const int ne = topo.num_edges(), nv = topo.num_vertices();
  igm.edge_transition.assign(ne, GridTransition{});
  double max_t = 0.0, max_x = 0.0;
  for (const auto& p : uv) max_x = std::max(max_x, p.cwiseAbs().maxCoeff());
  for (int e = 0; e < ne; ++e) {
    if (topo.is_boundary_edge(e)) continue;
    const int r = mod4(edge_rotation[e]);
    Vector2d tb;
    const Vector2d ta = edge_translation(topo, uv, e, r, &tb);
    const Vector2d t = (0.5 * (ta + tb)).array().round();
    const double res = std::max((ta - t).cwiseAbs().maxCoeff(), (tb - t).cwiseAbs().maxCoeff());
    st.max_translation_residual = std::max(st.max_translation_residual, res);
    if (res > tolerance) {
      std::ostringstream os;
      os << "edge " << e << ": translation (" << ta.x() << ", " << ta.y() << ") is not integer (residual " << res
         << ")";
      throw core::Error(core::ErrorCode::internal, os.str());
    }
    igm.edge_transition[e] = {r, static_cast<std::int64_t>(t.x()), static_cast<std::int64_t>(t.y())};
    max_t = std::max(max_t, t.cwiseAbs().maxCoeff());
  }
  // Global truncation grid: multiples of ulp(delta) stay exact under +- integers below delta.
  const double delta = std::ldexp(1.0, static_cast<int>(std::ceil(std::log2(max_x + max_t + 1.0))) + 1);

  igm.corner_uv.assign(uv.size(), Vector2d::Zero());
  std::vector<int> rho(uv.size(), 0);      // rotation chart(first corner) -> chart(corner)
  std::vector<char> done(uv.size(), 0);
  std::vector<int> order;
  auto cross = [&](int from_corner, int e, int to_corner) {  // transition chart(from) -> chart(to)
    const GridTransition& t = igm.edge_transition[e];
    const bool forward = HalfedgeMesh::face(topo.edge_h0(e)) == HalfedgeMesh::face(from_corner);
    return std::make_pair(forward, t);
  };
  for (int v = 0; v < nv; ++v) {
    if (topo.is_isolated_vertex(v)) continue;
    const int c0 = *topo.vertex_corners_begin(v);
    // 1) spanning tree over the corners of v, rotations only
    order.assign(1, c0);
    done[c0] = 1;
    rho[c0] = 0;
    std::vector<std::pair<int, int>> parent_edge(1, {-1, -1});
    for (size_t k = 0; k < order.size(); ++k) {
      const int c = order[k];
      const int nb[2] = {topo.twin(c) >= 0 ? HalfedgeMesh::next(topo.twin(c)) : -1,
                         topo.twin(HalfedgeMesh::prev(c))};
      const int ed[2] = {topo.edge(c), topo.edge(HalfedgeMesh::prev(c))};
      for (int s = 0; s < 2; ++s) {
        const int d = nb[s];
        if (d < 0 || done[d]) continue;
        done[d] = 1;
        const auto [fw, t] = cross(c, ed[s], d);
        rho[d] = mod4(rho[c] + (fw ? t.rotation : -t.rotation));
        order.push_back(d);
        parent_edge.push_back({c, ed[s]});
      }
    }
    // 2) which coordinates of chart(c0) must be integer
    bool need[2] = {false, false};
    if (quarters[v] != 0) need[0] = need[1] = true;
    for (const int c : order) {
      const int hs[2] = {c, HalfedgeMesh::prev(c)};
      for (const int h : hs) {
        const int e = topo.edge(h);
        if (!edge_feature[e] && !topo.is_boundary_edge(e)) continue;
        const Vector2d dd = uv[HalfedgeMesh::next(h)] - uv[h];
        const int k = std::abs(dd.x()) <= std::abs(dd.y()) ? 0 : 1;  // constant coordinate in chart(c)
        need[rho[c] % 2 == 0 ? k : 1 - k] = true;
      }
    }
    // 3) first corner: snap or truncate; then propagate exactly along the tree
    Vector2d p = uv[c0];
    for (int k = 0; k < 2; ++k) {
      if (need[k]) {
        const double rk = std::round(p[k]);
        st.max_snap = std::max(st.max_snap, std::abs(p[k] - rk));
        if (std::abs(p[k] - rk) > tolerance) {
          std::ostringstream os;
          os << "vertex " << v << ": integer-constrained coordinate " << p[k] << " is not integer";
          throw core::Error(core::ErrorCode::internal, os.str());
        }
        p[k] = rk;
      } else {
        p[k] = (p[k] + delta) - delta;
      }
    }
    igm.corner_uv[c0] = p;
    for (size_t k = 1; k < order.size(); ++k) {
      const int d = order[k], c = parent_edge[k].first, e = parent_edge[k].second;
      const auto [fw, t] = cross(c, e, d);
      igm.corner_uv[d] = fw ? apply(t, igm.corner_uv[c]) : apply_inverse(t, igm.corner_uv[c]);
    }
    for (const int c : order) st.max_move = std::max(st.max_move, (igm.corner_uv[c] - uv[c]).cwiseAbs().maxCoeff());
  }
  if (stats) *stats = st;
  return igm;
}

}  // namespace rsp::quantize

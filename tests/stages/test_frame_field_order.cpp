// Vertex-order independence of the corner-sign walk (issue 8): the sign cut of an odd cone lies where
// the walk around the vertex starts, so the start is chosen by geometry (reference_frame.cpp,
// canonical_corner), not by the corner numbering. The all-feature octahedron has 8 odd cones (the face
// barycentres, index +1/4) whose whole ring is fixed: rsp leaves them unpinned, so their cut enters the
// discrete problem. A renumbered copy (vertices and faces shuffled, corners rotated inside each face) must
// give the same cut edges and the same rsp solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/rsp/rsp_solver.h"

namespace rsp::stages {
namespace {

using Key = std::array<double, 3>;
Key key_of(const core::Mesh& m, int v) { return {m.vertices(v, 0), m.vertices(v, 1), m.vertices(v, 2)}; }

core::Mesh octahedron() {
  core::Mesh m;
  m.vertices.resize(6, 3);
  m.vertices << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  m.triangles.resize(8, 3);
  m.triangles << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  core::normalize_area(m);
  return m;
}

// Shuffled vertices and faces, each face's corners rotated by a random offset (orientation kept).
core::Mesh renumbered(const core::Mesh& in, unsigned seed) {
  const int nv = in.num_vertices(), nf = in.num_faces();
  std::vector<int> pv(nv), pf(nf);
  std::iota(pv.begin(), pv.end(), 0);
  std::iota(pf.begin(), pf.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(pv.begin(), pv.end(), rng);
  std::shuffle(pf.begin(), pf.end(), rng);
  core::Mesh out;
  out.vertices.resize(nv, 3);
  out.triangles.resize(nf, 3);
  for (int v = 0; v < nv; ++v) out.vertices.row(pv[v]) = in.vertices.row(v);
  for (int f = 0; f < nf; ++f) {
    const int r = static_cast<int>(rng() % 3);
    for (int c = 0; c < 3; ++c) out.triangles(pf[f], c) = pv[in.triangles(f, (c + r) % 3)];
  }
  return out;
}

struct OrderRun {
  FeatureMesh fm;
  FrameField field;
  RspSolution sol;
  std::set<std::pair<Key, Key>> cut_edges;  // per odd cone: (cone, far end of the edge its walk wraps across)
  std::map<Key, double> u, v;               // per vertex position
};

OrderRun run(const core::Mesh& mesh) {
  OrderRun r;
  r.fm = detect_features(mesh);
  r.field = compute_frame_field(r.fm);
  const core::HalfedgeMesh topo(r.fm.mesh.triangles, r.fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(r.fm.mesh, topo);
  r.sol = solve_rsp(topo, geom, r.field, r.fm.edge_constrained, RspOptions{});
  for (int x = 0; x < topo.num_vertices(); ++x) {
    r.u[key_of(r.fm.mesh, x)] = r.sol.u[x];
    r.v[key_of(r.fm.mesh, x)] = r.sol.v[x];
    if (!r.field.vertex_odd_cone[x]) continue;
    // The wrap-around crossing: corner c to the next ccw corner c' across edge e with
    // s_c' != s_c (-1)^k_e (exactly one such crossing at an odd cone).
    const int* ring = topo.vertex_corners_begin(x);
    const int deg = static_cast<int>(topo.vertex_corners_end(x) - ring);
    int wraps = 0;
    for (int j = 0; j < deg; ++j) {
      const int c = ring[j], next = ring[(j + 1) % deg];
      const int hin = core::HalfedgeMesh::prev(c);
      const int parity = (r.field.edge_jump[topo.edge(hin)] % 2 != 0) ? -1 : 1;
      if (r.field.corner_sign[next] != r.field.corner_sign[c] * parity) {
        ++wraps;
        r.cut_edges.insert({key_of(r.fm.mesh, x), key_of(r.fm.mesh, topo.from(hin))});
      }
    }
    EXPECT_EQ(wraps, 1) << "odd cone " << x;
  }
  return r;
}

TEST(FrameFieldOrder, OddConeSignCutsFollowTheGeometryNotTheNumbering) {
  const core::Mesh mesh = octahedron();
  const OrderRun a = run(mesh);
  ASSERT_EQ(a.fm.mesh.num_faces(), 24);  // every face split at its barycentre
  int odd = 0;
  for (char c : a.field.vertex_odd_cone) odd += c;
  EXPECT_EQ(odd, 8);
  EXPECT_EQ(a.sol.num_free_odd_cones, 8);  // their rings are fixed: not pinned, the cut matters
  ASSERT_TRUE(a.sol.converged) << a.sol.failure;
  ASSERT_EQ(a.cut_edges.size(), 8u);
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    const OrderRun b = run(renumbered(mesh, seed));
    ASSERT_TRUE(b.sol.converged) << b.sol.failure;
    EXPECT_EQ(a.cut_edges, b.cut_edges) << "seed " << seed;
    double du = 0, dv = 0;
    for (const auto& [k, val] : a.u) du = std::max(du, std::abs(val - b.u.at(k)));
    // |v|: at a vertex that is not an odd cone the sign of v is a gauge (all its corner signs flip with
    // the start corner, and tied corners may be ordered by round-off); the cut edges above fix the rest.
    for (const auto& [k, val] : a.v) dv = std::max(dv, std::abs(std::abs(val) - std::abs(b.v.at(k))));
    EXPECT_LT(du, 1e-9) << "seed " << seed;
    EXPECT_LT(dv, 1e-9) << "seed " << seed;
  }
}

TEST(FrameFieldOrder, FreeVertexWalkStartsAtTheWidestCorner) {
  // An odd cone off the constraints with a fixed ring starts its walk (sign +1) at its widest corner.
  // Flat fan whose centre has one 100 deg corner and five 52 deg corners, rim edges constrained, with a
  // +1/4 cone at the centre (the cross at polar angle t points along t / 4, so one ring edge carries an
  // odd jump): the widest corner has sign +1 and the sign flips on the crossing into it, whatever the
  // numbering (6 renumberings).
  core::Mesh m;
  const int n = 6;
  m.vertices.resize(n + 1, 3);
  m.vertices.row(0) << 0, 0, 0;
  double a = 0;
  for (int k = 0; k < n; ++k) {
    m.vertices.row(1 + k) << std::cos(a), std::sin(a), 0.0;
    a += (k == 0 ? 100.0 : 52.0) * M_PI / 180.0;
  }
  m.triangles.resize(n, 3);
  for (int k = 0; k < n; ++k) m.triangles.row(k) << 0, 1 + k, 1 + (k + 1) % n;
  int differs_from_numbering = 0;  // renumberings where the old rule (first ring corner) gives other signs
  for (unsigned seed : {0u, 3u, 7u, 9u, 12u, 21u, 33u}) {
    const core::Mesh mm = seed == 0 ? m : renumbered(m, seed);
    const core::HalfedgeMesh topo(mm.triangles, mm.num_vertices());
    const core::Geometry geom = core::compute_geometry(mm, topo);
    int centre = 0;
    while (mm.vertices.row(centre).norm() > 0) ++centre;
    std::vector<double> xi(topo.num_faces());
    for (int f = 0; f < topo.num_faces(); ++f) {
      core::Vec3 c = core::Vec3::Zero();
      for (int k = 0; k < 3; ++k) c += mm.vertices.row(mm.triangles(f, k)).transpose() / 3.0;
      const double t = std::atan2(c.y(), c.x()) < 0 ? std::atan2(c.y(), c.x()) + 2 * M_PI : std::atan2(c.y(), c.x());
      xi[f] = geom.angle_in_face(f, core::Vec3(std::cos(t / 4), std::sin(t / 4), 0.0));
    }
    // The rim is constrained: every ring face has a constrained edge (a fixed ring), the centre has none.
    std::vector<char> rim(topo.num_edges(), 0);
    for (int e = 0; e < topo.num_edges(); ++e) rim[e] = topo.is_boundary_edge(e);
    const FrameField ff = build_reference_frame(topo, geom, xi, rim);
    const FrameField by_numbering = build_reference_frame(topo, geom, xi, rim, 0, false);
    if (seed != 0 && by_numbering.corner_sign != ff.corner_sign) ++differs_from_numbering;
    ASSERT_EQ(ff.vertex_index[centre], 0.25) << "seed " << seed;
    ASSERT_EQ(ff.vertex_odd_cone[centre], 1);
    const int* ring = topo.vertex_corners_begin(centre);
    const int deg = static_cast<int>(topo.vertex_corners_end(centre) - ring);
    int widest = 0;
    for (int j = 1; j < deg; ++j)
      if (geom.corner_angle[ring[j]] > geom.corner_angle[ring[widest]]) widest = j;
    EXPECT_NEAR(geom.corner_angle[ring[widest]], 100.0 * M_PI / 180.0, 1e-9);
    EXPECT_EQ(ff.corner_sign[ring[widest]], 1) << "seed " << seed;
    // The wrap-around crossing enters the widest corner.
    const int before = ring[(widest + deg - 1) % deg];
    const int parity = (ff.edge_jump[topo.edge(core::HalfedgeMesh::prev(before))] % 2 != 0) ? -1 : 1;
    EXPECT_NE(ff.corner_sign[ring[widest]], ff.corner_sign[before] * parity) << "seed " << seed;
  }
  EXPECT_GT(differs_from_numbering, 0);  // the renumberings do move the numbering-based cut
}

}  // namespace
}  // namespace rsp::stages

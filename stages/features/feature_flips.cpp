#include "stages/features/feature_flips.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <unordered_set>

#include "core/halfedge.h"

namespace rsp::stages {
namespace {

using Pair = std::pair<int, int>;
Pair undirected(int a, int b) { return a < b ? Pair(a, b) : Pair(b, a); }
std::uint64_t key(int a, int b) {
  const Pair p = undirected(a, b);
  return (static_cast<std::uint64_t>(p.first) << 32) | static_cast<std::uint32_t>(p.second);
}

core::Vec3 row(const core::Mesh& m, int v) { return m.vertices.row(v).transpose(); }

double angle_at(const core::Mesh& m, int a, int b, int c) {  // corner angle at a of triangle (a, b, c)
  const core::Vec3 u = row(m, b) - row(m, a), w = row(m, c) - row(m, a);
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

core::Vec3 unit_normal(const core::Mesh& m, int a, int b, int c) {
  const core::Vec3 n = (row(m, b) - row(m, a)).cross(row(m, c) - row(m, a));
  const double len = n.norm();
  return len > 0 ? core::Vec3(n / len) : core::Vec3::Zero();
}

double dihedral(const core::Vec3& n0, const core::Vec3& n1) { return std::atan2(n0.cross(n1).norm(), n0.dot(n1)); }

bool lex_less(const core::Vec3& a, const core::Vec3& b) {
  return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]);
}

struct Candidate {
  double widest;      // widest opposite corner (radians)
  core::Vec3 mid;     // edge midpoint (tie break)
  int f0, f1, a, b, o0, o1;
};

}  // namespace

int flip_cap_edges(core::Mesh& mesh, const std::vector<Pair>& protected_pairs, double obtuse_angle_deg,
                   double max_dihedral_deg) {
  if (!(obtuse_angle_deg < 180.0) || mesh.num_faces() == 0) return 0;
  const double obtuse = obtuse_angle_deg * M_PI / 180.0, max_dih = max_dihedral_deg * M_PI / 180.0;
  int flips = 0;
  for (int sweep = 0; sweep < 32; ++sweep) {
    const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
    std::unordered_set<std::uint64_t> edges;
    edges.reserve(2 * topo.num_edges());
    for (int e = 0; e < topo.num_edges(); ++e) edges.insert(key(topo.from(topo.edge_h0(e)), topo.to(topo.edge_h0(e))));
    std::vector<Candidate> cand;
    for (int e = 0; e < topo.num_edges(); ++e) {
      if (topo.is_boundary_edge(e)) continue;
      const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
      const int a = topo.from(h0), b = topo.to(h0), o0 = topo.opposite_vertex(h0), o1 = topo.opposite_vertex(h1);
      if (o0 == o1 || std::binary_search(protected_pairs.begin(), protected_pairs.end(), undirected(a, b))) continue;
      const double al = angle_at(mesh, o0, a, b), be = angle_at(mesh, o1, b, a);
      if (std::max(al, be) <= obtuse || al + be <= M_PI) continue;
      const core::Vec3 n0 = unit_normal(mesh, a, b, o0), n1 = unit_normal(mesh, b, a, o1);
      if (dihedral(n0, n1) > max_dih) continue;
      // After the flip: triangles (o0, a, o1) and (o1, b, o0), same orientation (their own dihedral is
      // not tested: the normals of caps are ill-conditioned).
      const core::Vec3 m0 = unit_normal(mesh, o0, a, o1), m1 = unit_normal(mesh, o1, b, o0);
      const core::Vec3 avg = n0 + n1;
      if (m0.dot(avg) <= 0 || m1.dot(avg) <= 0) continue;
      cand.push_back({std::max(al, be), 0.5 * (row(mesh, a) + row(mesh, b)), h0 / 3, h1 / 3, a, b, o0, o1});
    }
    if (cand.empty()) break;
    std::sort(cand.begin(), cand.end(), [](const Candidate& p, const Candidate& q) {
      if (p.widest != q.widest) return p.widest > q.widest;
      return lex_less(p.mid, q.mid);
    });
    std::vector<char> touched(mesh.num_faces(), 0);
    int done = 0;
    for (const Candidate& c : cand) {
      if (touched[c.f0] || touched[c.f1] || edges.count(key(c.o0, c.o1))) continue;
      touched[c.f0] = touched[c.f1] = 1;
      edges.insert(key(c.o0, c.o1));
      mesh.triangles.row(c.f0) << c.o0, c.a, c.o1;
      mesh.triangles.row(c.f1) << c.o1, c.b, c.o0;
      ++done;
    }
    flips += done;
    if (done == 0) break;
  }
  return flips;
}

}  // namespace rsp::stages

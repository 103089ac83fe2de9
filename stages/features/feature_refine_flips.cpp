#include "stages/features/feature_refine_flips.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <unordered_map>

namespace rsp::stages {
namespace {

using Pair = std::pair<int, int>;
Pair undirected(int a, int b) { return a < b ? Pair(a, b) : Pair(b, a); }
std::uint64_t key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

double angle_at(const std::vector<core::Vec3>& pos, int a, int b, int c) {  // corner at a of (a, b, c)
  const core::Vec3 u = pos[b] - pos[a], w = pos[c] - pos[a];
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

double min_angle(const std::vector<core::Vec3>& pos, int a, int b, int c) {
  return std::min({angle_at(pos, a, b, c), angle_at(pos, b, c, a), angle_at(pos, c, a, b)});
}

core::Vec3 normal(const std::vector<core::Vec3>& pos, int a, int b, int c) {
  const core::Vec3 n = (pos[b] - pos[a]).cross(pos[c] - pos[a]);
  const double len = n.norm();
  return len > 0 ? core::Vec3(n / len) : core::Vec3::Zero();
}

bool lex_less(const core::Vec3& a, const core::Vec3& b) { return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]); }

struct Candidate {
  double old_min;  // smaller minimum angle of the two triangles before the flip (radians)
  double new_min;  // and after
  core::Vec3 mid;  // edge midpoint (tie break)
  int a, b;        // directed edge a -> b (a < b)
};

}  // namespace

int flip_refined_slivers(std::vector<std::array<int, 3>>& tris, const std::vector<core::Vec3>& pos,
                         const std::vector<Pair>& constrained, int first_new_vertex, const RefineFlipOptions& options) {
  const int nv = static_cast<int>(pos.size());
  if (first_new_vertex >= nv) return 0;
  auto is_constrained = [&](int a, int b) {
    return std::binary_search(constrained.begin(), constrained.end(), undirected(a, b));
  };
  std::vector<char> on_curve(nv, 0);
  for (const Pair& p : constrained) on_curve[p.first] = on_curve[p.second] = 1;
  std::unordered_map<std::uint64_t, int> face_of;  // directed halfedge (a, b) -> face
  face_of.reserve(tris.size() * 4);
  std::vector<int> degree(nv, 0);
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) {
      face_of[key(tris[f][c], tris[f][(c + 1) % 3])] = f;
      ++degree[tris[f][c]];
    }
  std::vector<char> on_boundary(nv, 0);  // flips keep the boundary (only interior edges are flipped)
  for (const auto& t : tris)
    for (int c = 0; c < 3; ++c)
      if (!face_of.count(key(t[(c + 1) % 3], t[c]))) on_boundary[t[c]] = on_boundary[t[(c + 1) % 3]] = 1;
  auto third = [&](int f, int a, int b) {  // vertex of face f other than a and b
    for (int c = 0; c < 3; ++c)
      if (tris[f][c] != a && tris[f][c] != b) return tris[f][c];
    return -1;
  };
  auto find_face = [&](int a, int b) {
    const auto it = face_of.find(key(a, b));
    return it == face_of.end() ? -1 : it->second;
  };
  // Faces and angle of the sector at curve vertex v (between constrained edges) holding the free edge v-x.
  auto sector_at = [&](int v, int x, int& faces, double& angle) {
    faces = 0;
    angle = 0.0;
    for (int dir = 0; dir < 2; ++dir) {  // 0: ccw from edge v-x, 1: cw
      int y = x;
      for (int guard = 0; guard <= degree[v]; ++guard) {
        const int f = dir == 0 ? find_face(v, y) : find_face(y, v);
        if (f < 0) break;
        // The ccw walk counts the faces of (v, y), the cw walk those of (y, v): each face once.
        const int z = third(f, v, y);
        ++faces;
        angle += angle_at(pos, v, y, z);
        if (is_constrained(v, z) || z == x) break;
        y = z;
      }
    }
  };
  const double max_dihedral = options.max_dihedral_deg * M_PI / 180.0;
  const double wedge = options.wedge_angle_deg * M_PI / 180.0;
  const double below = options.below_angle_deg * M_PI / 180.0;
  // Validity of flipping a -> b (see the header); old/new minimum angles.
  auto evaluate = [&](int a, int b, double& old_min, double& new_min) {
    if (is_constrained(a, b)) return false;
    const int f0 = find_face(a, b), f1 = find_face(b, a);
    if (f0 < 0 || f1 < 0) return false;
    const int o0 = third(f0, a, b), o1 = third(f1, b, a);
    if (o0 == o1 || find_face(o0, o1) >= 0 || find_face(o1, o0) >= 0) return false;
    if (std::max({a, b, o0, o1}) < first_new_vertex) return false;
    if (on_curve[o0] && on_curve[o1]) return false;
    if ((is_constrained(o0, a) && is_constrained(a, o1)) || (is_constrained(o1, b) && is_constrained(b, o0))) return false;
    old_min = std::min(min_angle(pos, a, b, o0), min_angle(pos, b, a, o1));
    if (!(old_min < below)) return false;
    new_min = std::min(min_angle(pos, o0, a, o1), min_angle(pos, o1, b, o0));
    if (!(new_min > old_min + 1e-9)) return false;
    const core::Vec3 n0 = normal(pos, a, b, o0), n1 = normal(pos, b, a, o1);
    if (std::atan2(n0.cross(n1).norm(), n0.dot(n1)) > max_dihedral) return false;
    const core::Vec3 avg = n0 + n1;
    if (normal(pos, o0, a, o1).dot(avg) <= 0 || normal(pos, o1, b, o0).dot(avg) <= 0) return false;
    for (const auto& [v, x] : {Pair(a, b), Pair(b, a)}) {
      if (!on_curve[v]) {
        if (!on_boundary[v] && degree[v] - 1 < 3) return false;
        continue;
      }
      int faces = 0;
      double angle = 0.0;
      sector_at(v, x, faces, angle);
      if (faces - 1 < (angle < wedge ? options.min_wedge_faces : 3)) return false;
    }
    return true;
  };
  int flips = 0;
  for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
    std::vector<Candidate> cand;
    for (int f = 0; f < static_cast<int>(tris.size()); ++f)
      for (int c = 0; c < 3; ++c) {
        const int a = tris[f][c], b = tris[f][(c + 1) % 3];
        double old_min = 0, new_min = 0;
        if (a < b && evaluate(a, b, old_min, new_min)) cand.push_back({old_min, new_min, 0.5 * (pos[a] + pos[b]), a, b});
      }
    if (cand.empty()) break;
    std::sort(cand.begin(), cand.end(), [](const Candidate& p, const Candidate& q) {
      if (p.old_min != q.old_min) return p.old_min < q.old_min;
      if (p.new_min != q.new_min) return p.new_min > q.new_min;
      return lex_less(p.mid, q.mid);
    });
    int done = 0;
    for (const Candidate& c : cand) {
      double old_min = 0, new_min = 0;
      if (!evaluate(c.a, c.b, old_min, new_min)) continue;  // an earlier flip of this sweep changed it
      const int a = c.a, b = c.b, f0 = find_face(a, b), f1 = find_face(b, a);
      const int o0 = third(f0, a, b), o1 = third(f1, b, a);
      for (int f : {f0, f1})
        for (int k = 0; k < 3; ++k) face_of.erase(key(tris[f][k], tris[f][(k + 1) % 3]));
      tris[f0] = {o0, a, o1};
      tris[f1] = {o1, b, o0};
      for (int f : {f0, f1})
        for (int k = 0; k < 3; ++k) face_of[key(tris[f][k], tris[f][(k + 1) % 3])] = f;
      --degree[a], --degree[b], ++degree[o0], ++degree[o1];
      ++done;
    }
    flips += done;
    if (done == 0) break;
  }
  return flips;
}

}  // namespace rsp::stages

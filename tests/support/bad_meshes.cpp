#include "tests/support/bad_meshes.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rsp::testing {
namespace {

using core::ErrorCode;

// Octahedron, ccw about the outward normal; 0-based face list (written 1-based).
const double kVerts[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
const int kFaces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                          {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};

struct ObjBuilder {
  std::ostringstream os;
  int num_vertices = 0;
  void v(double x, double y, double z) { os << "v " << x << " " << y << " " << z << "\n"; ++num_vertices; }
  void v_raw(const std::string& line) { os << line << "\n"; ++num_vertices; }
  void f(int a, int b, int c) { os << "f " << a + 1 << " " << b + 1 << " " << c + 1 << "\n"; }
  // Octahedron vertices translated by dx; faces use `base` as vertex offset (or the map).
  void octahedron_vertices(double dx) { for (auto& p : kVerts) v(p[0] + dx, p[1], p[2]); }
  void octahedron_faces(const int* map) { for (auto& t : kFaces) f(map[t[0]], map[t[1]], map[t[2]]); }
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write test file " + path);
}

const int kIdentity[6] = {0, 1, 2, 3, 4, 5};

}  // namespace

core::Mesh moebius_strip_mesh() {
  const int n = 8;
  core::Mesh m;
  m.vertices.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double u = 2 * M_PI * i / n;
    for (int s = 0; s < 2; ++s) {
      const double w = s ? -0.3 : 0.3;
      m.vertices.row(2 * i + s) << (1 + w * std::cos(u / 2)) * std::cos(u), (1 + w * std::cos(u / 2)) * std::sin(u),
          w * std::sin(u / 2);
    }
  }
  m.triangles.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int t0 = 2 * i, b0 = 2 * i + 1;
    const int t1 = i + 1 < n ? 2 * (i + 1) : 1, b1 = i + 1 < n ? 2 * (i + 1) + 1 : 0;  // twist at the seam
    m.triangles.row(2 * i) << t0, b0, b1;
    m.triangles.row(2 * i + 1) << t0, b1, t1;
  }
  return m;
}

const char* bad_mesh_kind_name(BadMeshKind kind) {
  switch (kind) {
    case BadMeshKind::missing_file: return "missing_file";
    case BadMeshKind::unknown_extension: return "unknown_extension";
    case BadMeshKind::truncated_off: return "truncated_off";
    case BadMeshKind::empty: return "empty";
    case BadMeshKind::index_out_of_range: return "index_out_of_range";
    case BadMeshKind::repeated_vertex: return "repeated_vertex";
    case BadMeshKind::non_finite: return "non_finite";
    case BadMeshKind::degenerate: return "degenerate";
    case BadMeshKind::duplicate_face: return "duplicate_face";
    case BadMeshKind::non_manifold_edge: return "non_manifold_edge";
    case BadMeshKind::inconsistent_orientation: return "inconsistent_orientation";
    case BadMeshKind::non_manifold_vertex: return "non_manifold_vertex";
    case BadMeshKind::multiple_components: return "multiple_components";
    case BadMeshKind::non_orientable: return "non_orientable";
  }
  return "unknown";
}

std::vector<BadMeshKind> validate_rejected_kinds() {
  std::vector<BadMeshKind> kinds;
  for (int k = 0; k <= static_cast<int>(BadMeshKind::non_orientable); ++k)
    kinds.push_back(static_cast<BadMeshKind>(k));
  return kinds;
}

std::vector<BadMeshKind> repaired_mesh_kinds() {
  return {BadMeshKind::inconsistent_orientation, BadMeshKind::non_manifold_vertex, BadMeshKind::multiple_components};
}

std::vector<BadMeshKind> all_bad_mesh_kinds() {
  std::vector<BadMeshKind> kinds;
  const auto repaired = repaired_mesh_kinds();
  for (BadMeshKind k : validate_rejected_kinds())
    if (std::find(repaired.begin(), repaired.end(), k) == repaired.end()) kinds.push_back(k);
  return kinds;
}

std::string octahedron_obj_text() {
  ObjBuilder b;
  b.octahedron_vertices(0);
  b.octahedron_faces(kIdentity);
  return b.os.str();
}

BadMeshCase write_bad_mesh(BadMeshKind kind, const std::string& dir) {
  BadMeshCase c{kind, bad_mesh_kind_name(kind), "", ErrorCode::bad_input_data, {}};
  ObjBuilder b;
  auto obj = [&](const std::string& name) {
    c.path = dir + "/" + name + ".obj";
    write_text(c.path, b.os.str());
  };
  switch (kind) {
    case BadMeshKind::missing_file:
      c.path = dir + "/does_not_exist.obj";
      c.code = ErrorCode::missing_input;
      c.message_fragments = {"does_not_exist.obj", "does not exist"};
      return c;
    case BadMeshKind::unknown_extension:
      c.path = dir + "/octahedron.xyz";
      write_text(c.path, octahedron_obj_text());
      c.message_fragments = {"unsupported mesh format '.xyz'", ".obj, .off, .ply, .stl"};
      return c;
    case BadMeshKind::truncated_off: {
      std::ostringstream os;
      os << "OFF\n6 8 12\n";
      for (auto& p : kVerts) os << p[0] << " " << p[1] << " " << p[2] << "\n";
      for (int f = 0; f < 5; ++f) os << "3 " << kFaces[f][0] << " " << kFaces[f][1] << " " << kFaces[f][2] << "\n";
      c.path = dir + "/truncated_off.off";
      write_text(c.path, os.str());
      c.message_fragments = {"3 of 8 faces", "only 5 parsed"};
      return c;
    }
    case BadMeshKind::empty:
      b.octahedron_vertices(0);
      obj("empty");
      c.message_fragments = {"empty mesh", "no faces"};
      return c;
    case BadMeshKind::index_out_of_range:
      b.octahedron_vertices(0);
      for (int f = 0; f < 7; ++f) b.f(kFaces[f][0], kFaces[f][1], kFaces[f][2]);
      b.f(0, 3, 98);
      obj("index_out_of_range");
      c.message_fragments = {"out of range", "face 7", "vertex 98", "6 vertices"};
      return c;
    case BadMeshKind::repeated_vertex:
      b.octahedron_vertices(0);
      for (int f = 0; f < 8; ++f) f == 3 ? b.f(3, 0, 0) : b.f(kFaces[f][0], kFaces[f][1], kFaces[f][2]);
      obj("repeated_vertex");
      c.message_fragments = {"face 3 repeats vertex 0"};
      return c;
    case BadMeshKind::non_finite:
      for (int i = 0; i < 6; ++i) i == 4 ? b.v_raw("v nan 0 1") : b.v(kVerts[i][0], kVerts[i][1], kVerts[i][2]);
      b.octahedron_faces(kIdentity);
      obj("non_finite");
      c.message_fragments = {"non-finite coordinate", "vertex 4"};
      return c;
    case BadMeshKind::degenerate:
      b.octahedron_vertices(0);
      b.v(0.5, 0.5, 0);    // 6: midpoint of 0 and 2
      b.v(-0.5, -0.5, 0);  // 7: midpoint of 1 and 3
      b.octahedron_faces(kIdentity);
      b.f(0, 6, 2);
      b.f(1, 7, 3);
      obj("degenerate");
      c.message_fragments = {"2 degenerate (zero-area) triangles", "face 8", "(0, 6, 2)"};
      return c;
    case BadMeshKind::duplicate_face:
      b.octahedron_vertices(0);
      b.octahedron_faces(kIdentity);
      b.f(4, 3, 1);  // face 2 = (1, 3, 4) reversed
      obj("duplicate_face");
      c.message_fragments = {"duplicate faces", "faces 2 and 8"};
      return c;
    case BadMeshKind::non_manifold_edge:
      b.octahedron_vertices(0);
      b.v(1, 1, 1);  // 6
      b.octahedron_faces(kIdentity);
      b.f(0, 2, 6);
      obj("non_manifold_edge");
      c.message_fragments = {"non-manifold edge between vertices 0 and 2", "3 faces (0, 4, 8)"};
      return c;
    case BadMeshKind::inconsistent_orientation:
      b.octahedron_vertices(0);
      for (int f = 0; f < 8; ++f) f == 5 ? b.f(2, 1, 5) : b.f(kFaces[f][0], kFaces[f][1], kFaces[f][2]);
      obj("inconsistent_orientation");
      c.message_fragments = {"inconsistent orientation", "faces 1 and 5", "edge 2 -> 1"};
      return c;
    case BadMeshKind::non_manifold_vertex: {
      b.octahedron_vertices(0);
      for (int i = 0; i < 6; ++i)
        if (i != 1) b.v(kVerts[i][0] + 2, kVerts[i][1], kVerts[i][2]);  // 6..10; its vertex 1 is vertex 0
      const int second[6] = {6, 0, 7, 8, 9, 10};
      b.octahedron_faces(kIdentity);
      b.octahedron_faces(second);
      obj("non_manifold_vertex");
      c.message_fragments = {"non-manifold vertex 0", "2 separate fans"};
      return c;
    }
    case BadMeshKind::multiple_components: {
      b.octahedron_vertices(0);
      b.octahedron_vertices(5);
      const int second[6] = {6, 7, 8, 9, 10, 11};
      b.octahedron_faces(kIdentity);
      b.octahedron_faces(second);
      obj("multiple_components");
      c.message_fragments = {"2 connected components", "8, 8", "allow_multiple_components"};
      return c;
    }
    case BadMeshKind::non_orientable: {
      const core::Mesh m = moebius_strip_mesh();
      for (int i = 0; i < m.num_vertices(); ++i) b.v(m.vertices(i, 0), m.vertices(i, 1), m.vertices(i, 2));
      for (int f = 0; f < m.num_faces(); ++f) b.f(m.triangles(f, 0), m.triangles(f, 1), m.triangles(f, 2));
      obj("moebius_strip");
      c.message_fragments = {"non-orientable surface"};
      return c;
    }
  }
  throw std::logic_error("unknown BadMeshKind");
}

}  // namespace rsp::testing

// Mesh I/O: exact round trips, every supported format read from files written here, error cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <algorithm>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/validate.h"
#include "tests/support/bad_meshes.h"

namespace rsp::core {
namespace {

namespace fs = std::filesystem;

class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("rsp_mesh_io_" + std::string(info->name()) + "_" +
                                        std::to_string(reinterpret_cast<uintptr_t>(this)));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& bytes) const {
    std::ofstream out(path(name), std::ios::binary);
    out << bytes;
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  fs::path dir_;
};

// Octahedron (ccw outward), shared by the format tests.
const double kOct[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
const int kOctF[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};

Mesh awkward_mesh() {
  Mesh m;
  m.vertices.resize(4, 3);
  m.vertices << 1.0 / 3.0, -0.1, 3.141592653589793, 1e-300, 1e20, -2.5e-7, 0.1 + 0.2, std::nextafter(1.0, 2.0), -0.0,
      123456.789012345678, -1e-17, 2.0 / 7.0;
  m.triangles.resize(4, 3);
  m.triangles << 0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2;
  return m;
}

void expect_identical(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  ASSERT_EQ(a.num_faces(), b.num_faces());
  for (int i = 0; i < a.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.vertices(i, k), b.vertices(i, k)) << "vertex " << i << " coord " << k;
  EXPECT_TRUE(a.triangles == b.triangles);
}

void expect_octahedron(const Mesh& m) {
  ASSERT_EQ(m.num_vertices(), 6);
  ASSERT_EQ(m.num_faces(), 8);
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.vertices(i, k), kOct[i][k]);
  for (int f = 0; f < 8; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.triangles(f, k), kOctF[f][k]);
}

template <class F>
void expect_error(F&& f, ErrorCode code, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    for (const auto& frag : fragments) EXPECT_NE(std::string(e.what()).find(frag), std::string::npos)
        << "message '" << e.what() << "' lacks '" << frag << "'";
  }
}

template <class T>
void put_le(std::string& s, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  const uint16_t one = 1;
  if (*reinterpret_cast<const unsigned char*>(&one) != 1) std::reverse(b, b + sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}
template <class T>
void put_be(std::string& s, T v) {
  std::string le;
  put_le(le, v);
  s.append(le.rbegin(), le.rend());
}

TEST_F(MeshIoTest, ObjRoundTripIsExactAndDeterministic) {
  const Mesh m = awkward_mesh();
  write_obj(path("a.obj"), m);
  ReadReport rep;
  const Mesh r = read_mesh(path("a.obj"), &rep);
  expect_identical(m, r);
  EXPECT_EQ(rep.format, "obj");
  EXPECT_EQ(rep.faces_in_file, 4);
  EXPECT_EQ(rep.faces_read, 4);
  write_obj(path("b.obj"), r);
  EXPECT_EQ(slurp(path("a.obj")), slurp(path("b.obj")));
  EXPECT_NE(slurp(path("a.obj")).find("v 0.33333333333333331 -0.10000000000000001 3.1415926535897931\n"),
            std::string::npos);
}

TEST_F(MeshIoTest, PlyRoundTripIsExactAndBinaryLittleEndian) {
  const Mesh m = awkward_mesh();
  write_ply(path("a.ply"), m);
  const std::string bytes = slurp(path("a.ply"));
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  const size_t header_end = bytes.find("end_header\n") + std::strlen("end_header\n");
  EXPECT_EQ(bytes.size() - header_end, 4u * 24u + 4u * 13u);  // 3 doubles per vertex; uchar + 3 ints per face
  ReadReport rep;
  const Mesh r = read_mesh(path("a.ply"), &rep);
  expect_identical(m, r);
  EXPECT_EQ(rep.format, "ply");
  write_ply(path("b.ply"), r);
  EXPECT_EQ(bytes, slurp(path("b.ply")));
}

TEST_F(MeshIoTest, ReadsObjWithAttributesNegativeIndicesAndQuads) {
  // Cube from 6 quads, written with texture/normal refs, comments, groups and relative indices.
  std::ostringstream os;
  os << "# cube\nmtllib none.mtl\no cube\n";
  for (int i = 0; i < 8; ++i) os << "v " << (i & 1) << " " << ((i >> 1) & 1) << " " << ((i >> 2) & 1) << "\n";
  os << "vt 0 0\nvn 0 0 1\ng sides\ns off\n";
  os << "f 1/1/1 3/1/1 4/1/1 2/1/1\n";  // z = 0, normal -z
  os << "f 5//1 6//1 8//1 7//1\n";      // z = 1
  os << "f -8 -7 -3 -4\n";              // y = 0: 1 2 6 5
  os << "f 3 7 8 4\n";                  // y = 1
  os << "f 1 5 7 3\n";                  // x = 0
  os << "  f 2 4 8 6  \r\n";            // x = 1 (leading blanks, CRLF)
  os << "l 1 2\n";
  write("cube.obj", os.str());
  ReadReport rep;
  Mesh m = read_mesh(path("cube.obj"), &rep);
  EXPECT_EQ(m.num_vertices(), 8);
  EXPECT_EQ(m.num_faces(), 12);
  EXPECT_EQ(rep.faces_in_file, 6);
  EXPECT_EQ(rep.faces_read, 6);
  EXPECT_EQ(rep.polygons_triangulated, 6);
  ASSERT_EQ(rep.warnings.size(), 1u);
  EXPECT_NE(rep.warnings[0].find("fan-triangulated 6 polygons"), std::string::npos);
  // Fan from the first corner: quad (0, 1, 5, 4) -> (0, 1, 5), (0, 5, 4).
  EXPECT_EQ(m.triangles(4, 0), 0);
  EXPECT_EQ(m.triangles(4, 1), 1);
  EXPECT_EQ(m.triangles(4, 2), 5);
  EXPECT_EQ(m.triangles(5, 0), 0);
  EXPECT_EQ(m.triangles(5, 1), 5);
  EXPECT_EQ(m.triangles(5, 2), 4);
  const ValidationReport v = validate_mesh(m);
  EXPECT_EQ(v.euler_characteristic, 2);
  EXPECT_EQ(v.genus, 0);
  EXPECT_EQ(v.num_edges, 18);
}

TEST_F(MeshIoTest, ReadsOffBothHeaderStyles) {
  for (bool counts_on_header_line : {false, true}) {
    std::ostringstream os;
    os << (counts_on_header_line ? "OFF 6 8 12\n" : "OFF\n# comment line\n6 8 12\n");
    for (auto& p : kOct) os << p[0] << " " << p[1] << " " << p[2] << "\n";
    os << "\n";
    for (auto& f : kOctF) os << "3 " << f[0] << " " << f[1] << " " << f[2] << " 255 0 0  # colored\n";
    write("oct.off", os.str());
    ReadReport rep;
    const Mesh m = read_mesh(path("oct.off"), &rep);
    expect_octahedron(m);
    EXPECT_EQ(rep.format, "off");
    EXPECT_EQ(rep.faces_in_file, 8);
    EXPECT_EQ(rep.polygons_triangulated, 0);
  }
}

TEST_F(MeshIoTest, ReadsAsciiPlyWithExtraPropertiesAndElements) {
  std::ostringstream os;
  os << "ply\nformat ascii 1.0\ncomment made by a test\nelement vertex 6\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nelement face 7\nproperty list uchar int vertex_indices\n"
        "property int flags\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (auto& p : kOct) os << p[0] << " " << p[1] << " " << p[2] << " 200\n";
  // Faces 0 and 1 of the octahedron (sharing edge 2-4) as one quad (4, 0, 2, 1): it fans into
  // (4, 0, 2), (4, 2, 1) = faces 0 and 1 with rotated corners.
  os << "4 4 0 2 1 7\n";
  for (int f = 2; f < 8; ++f) os << "3 " << kOctF[f][0] << " " << kOctF[f][1] << " " << kOctF[f][2] << " 0\n";
  os << "0 1\n";
  write("oct.ply", os.str());
  ReadReport rep;
  Mesh m = read_mesh(path("oct.ply"), &rep);
  EXPECT_EQ(m.num_vertices(), 6);
  EXPECT_EQ(m.num_faces(), 8);
  EXPECT_EQ(rep.faces_in_file, 7);
  EXPECT_EQ(rep.polygons_triangulated, 1);
  EXPECT_EQ(m.triangles(0, 0), 4);
  EXPECT_EQ(m.triangles(1, 2), 1);
  EXPECT_EQ(m.vertices(3, 1), -1.0);
  const ValidationReport v = validate_mesh(m);
  EXPECT_EQ(v.genus, 0);
  EXPECT_EQ(v.num_boundary_loops, 0);
}

std::string binary_ply_octahedron(bool little_endian, bool doubles) {
  std::string s = std::string("ply\nformat ") + (little_endian ? "binary_little_endian" : "binary_big_endian") +
                  " 1.0\nelement vertex 6\n";
  s += doubles ? "property double x\nproperty double y\nproperty double z\n"
               : "property float x\nproperty float y\nproperty float z\n";
  s += "property uchar alpha\nelement face 8\nproperty list uchar uint vertex_indices\nend_header\n";
  for (auto& p : kOct) {
    for (double x : p) {
      if (doubles) little_endian ? put_le(s, x) : put_be(s, x);
      else little_endian ? put_le(s, static_cast<float>(x)) : put_be(s, static_cast<float>(x));
    }
    s.push_back('\x7f');
  }
  for (auto& f : kOctF) {
    s.push_back('\x03');
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = static_cast<uint32_t>(f[k]);
      little_endian ? put_le(s, v) : put_be(s, v);
    }
  }
  return s;
}

TEST_F(MeshIoTest, ReadsBinaryPlyBothEndiannesses) {
  for (bool le : {true, false})
    for (bool dbl : {true, false}) {
      write("oct.ply", binary_ply_octahedron(le, dbl));
      ReadReport rep;
      SCOPED_TRACE(std::string(le ? "little" : "big") + (dbl ? " double" : " float"));
      expect_octahedron(read_mesh(path("oct.ply"), &rep));
      EXPECT_EQ(rep.faces_in_file, 8);
    }
}

TEST_F(MeshIoTest, TruncatedBinaryPlyReportsMissingFaces) {
  std::string s = binary_ply_octahedron(true, true);
  s.resize(s.size() - 13 * 3 - 5);  // last 3 faces gone, a partial 5th from the end
  write("cut.ply", s);
  expect_error([&] { read_mesh(path("cut.ply")); }, ErrorCode::bad_input_data, {"4 of 8 faces", "only 4 parsed"});
}

TEST_F(MeshIoTest, NonManifoldPlyEdgeIsNamedNotSilentlyRepaired) {
  // The case OpenMesh 9 "repairs" by duplicating vertices: edge (0, 1) used by three faces.
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty double x\nproperty double y\n"
                  "property double z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n";
  const double p[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0.5}};
  for (auto& q : p)
    for (double x : q) put_le(s, x);
  const int f[3][3] = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  for (auto& t : f) {
    s.push_back('\x03');
    for (int v : t) put_le(s, static_cast<int32_t>(v));
  }
  write("nm.ply", s);
  Mesh m = read_mesh(path("nm.ply"));
  EXPECT_EQ(m.num_vertices(), 5);  // no duplicated vertices
  EXPECT_EQ(m.num_faces(), 3);
  expect_error([&] { validate_mesh(m); }, ErrorCode::bad_input_data,
               {"non-manifold edge between vertices 0 and 1", "3 faces (0, 1, 2)"});
}

std::string ascii_stl_octahedron(double jitter) {
  std::ostringstream os;
  os.precision(17);
  os << "solid oct\n";
  int corner = 0;
  for (auto& f : kOctF) {
    os << "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k, ++corner) {
      const double d = (corner % 2) ? jitter : -jitter;
      os << "      vertex " << kOct[f[k]][0] + d << " " << kOct[f[k]][1] << " " << kOct[f[k]][2] - d << "\n";
    }
    os << "    endloop\n  endfacet\n";
  }
  os << "endsolid oct\n";
  return os.str();
}

TEST_F(MeshIoTest, ReadsAsciiStlAndWeldsDuplicateVertices) {
  for (double jitter : {0.0, 1e-9}) {  // 1e-9 is below 1e-7 * bbox diagonal (3.5e-7)
    SCOPED_TRACE(jitter);
    write("oct.stl", ascii_stl_octahedron(jitter));
    ReadReport rep;
    Mesh m = read_mesh(path("oct.stl"), &rep);
    EXPECT_EQ(rep.format, "stl");
    EXPECT_EQ(rep.faces_in_file, 8);
    EXPECT_EQ(rep.vertices_welded, 24 - 6);
    ASSERT_EQ(m.num_vertices(), 6);
    ASSERT_EQ(m.num_faces(), 8);
    // Vertices are numbered by first appearance: facet 0 = (0, 2, 4) becomes (0, 1, 2).
    EXPECT_EQ(m.triangles(0, 0), 0);
    EXPECT_EQ(m.triangles(0, 1), 1);
    EXPECT_EQ(m.triangles(0, 2), 2);
    EXPECT_NEAR(m.vertices(1, 1), 1.0, 0.0);
    const ValidationReport v = validate_mesh(m);
    EXPECT_EQ(v.genus, 0);
    EXPECT_EQ(v.num_edges, 12);
  }
  // A jitter far above the tolerance is not welded: corners with even / odd index stay apart.
  std::set<std::pair<int, int>> distinct;  // (octahedron vertex, corner parity)
  for (int c = 0; c < 24; ++c) distinct.insert({kOctF[c / 3][c % 3], c % 2});
  write("oct.stl", ascii_stl_octahedron(1e-3));
  ReadReport rep;
  const Mesh m = read_mesh(path("oct.stl"), &rep);
  EXPECT_EQ(m.num_vertices(), static_cast<int>(distinct.size()));
  EXPECT_GT(m.num_vertices(), 6);
  EXPECT_EQ(rep.vertices_welded, 24 - static_cast<int>(distinct.size()));
}

std::string binary_stl_octahedron(int facets_written) {
  std::string s = "solid binary file whose header starts like ascii";
  s.resize(80, ' ');
  put_le(s, static_cast<uint32_t>(8));
  for (int f = 0; f < facets_written; ++f) {
    for (int k = 0; k < 3; ++k) put_le(s, 0.0f);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) put_le(s, static_cast<float>(kOct[kOctF[f][c]][k]));
    put_le(s, static_cast<uint16_t>(0));
  }
  return s;
}

TEST_F(MeshIoTest, ReadsBinaryStlAndWeldsDuplicateVertices) {
  write("oct.stl", binary_stl_octahedron(8));
  ReadReport rep;
  Mesh m = read_mesh(path("oct.stl"), &rep);
  EXPECT_EQ(rep.faces_in_file, 8);
  EXPECT_EQ(rep.vertices_welded, 18);
  EXPECT_EQ(m.num_vertices(), 6);
  EXPECT_EQ(m.num_faces(), 8);
  const ValidationReport v = validate_mesh(m);
  EXPECT_EQ(v.euler_characteristic, 2);
  EXPECT_EQ(v.num_components, 1);
}

TEST_F(MeshIoTest, TruncatedBinaryStlReportsMissingFaces) {
  std::string s = binary_stl_octahedron(5);
  s += "xyz";  // not a full record
  write("cut.stl", s);
  expect_error([&] { read_mesh(path("cut.stl")); }, ErrorCode::bad_input_data, {"3 of 8 faces", "stl file"});
}

TEST_F(MeshIoTest, MissingUnreadableAndUnsupportedFiles) {
  expect_error([&] { read_mesh(path("nope.obj")); }, ErrorCode::missing_input, {"nope.obj", "does not exist"});
  expect_error([&] { read_mesh(dir_.string()); }, ErrorCode::missing_input, {"directory"});
  write("m.3ds", "whatever");
  expect_error([&] { read_mesh(path("m.3ds")); }, ErrorCode::bad_input_data,
               {"unsupported mesh format '.3ds'", "supported: .obj, .off, .ply, .stl"});
  write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
  expect_error([&] { read_mesh(path("m.obj")); }, ErrorCode::bad_input_data, {"face 0 on line 4 has 2 vertices"});
  write("m.obj", "v 0 0 0\nv 1 zero 0\n");
  expect_error([&] { read_mesh(path("m.obj")); }, ErrorCode::bad_input_data, {"'zero'", "line 2"});
  write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  expect_error([&] { read_mesh(path("m.obj")); }, ErrorCode::bad_input_data, {"index 0", "start at 1"});
  write("m.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n");
  expect_error([&] { read_mesh(path("m.ply")); }, ErrorCode::bad_input_data, {"lacks x, y or z"});
}

TEST_F(MeshIoTest, WriteToUnwritablePathIsIoError) {
  expect_error([&] { write_obj(path("no_such_dir/m.obj"), awkward_mesh()); }, ErrorCode::io, {"cannot open"});
  expect_error([&] { write_ply(path("no_such_dir/m.ply"), awkward_mesh()); }, ErrorCode::io, {"cannot open"});
}

TEST_F(MeshIoTest, ReadsSharedSpot) {
  const std::string spot = std::string(RSP_SHARED_DATA_DIR) + "/spot.obj";
  if (!fs::exists(spot)) GTEST_SKIP() << "shared data not found: " << spot;
  ReadReport rep;
  Mesh m = read_mesh(spot, &rep);
  EXPECT_EQ(m.num_vertices(), 2930);
  EXPECT_EQ(m.num_faces(), 5856);
  EXPECT_EQ(rep.faces_in_file, 5856);
  const ValidationReport v = validate_mesh(m);
  EXPECT_EQ(v.num_components, 1);
  EXPECT_EQ(v.num_boundary_loops, 0);
  EXPECT_EQ(v.genus, 0);
  EXPECT_EQ(v.num_edges, 3 * 5856 / 2);
}

}  // namespace
}  // namespace rsp::core

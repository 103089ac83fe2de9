// Untangler (QUANTIZE_EXTRACT.md 6.4 tests): random tangles of a planar disk with a fixed boundary
// end with every det > 0 (exact orient2d) and the linear constraints intact to 1e-12.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/exact_predicates.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "core/variable_reducer.h"
#include "quantize/untangle.h"

namespace rsp::quantize {
namespace {

using Eigen::Vector2d;

struct DiskProblem {
  core::Mesh mesh;
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<Vector2d, 3>> reference;
  std::vector<char> boundary;
};

DiskProblem make_disk_problem(int rings) {
  DiskProblem d;
  d.mesh = core::make_disk(rings);
  const core::HalfedgeMesh topo(d.mesh.triangles, d.mesh.num_vertices());
  d.boundary.assign(d.mesh.num_vertices(), 0);
  for (int v = 0; v < d.mesh.num_vertices(); ++v) d.boundary[v] = topo.is_boundary_vertex(v);
  for (int f = 0; f < d.mesh.num_faces(); ++f) {
    std::array<int, 3> t;
    std::array<Vector2d, 3> r;
    for (int c = 0; c < 3; ++c) {
      t[c] = d.mesh.triangles(f, c);
      r[c] = d.mesh.vertices.row(t[c]).head<2>().transpose();
    }
    d.faces.push_back(t);
    d.reference.push_back(r);
  }
  return d;
}

int count_non_positive(const DiskProblem& d, const Eigen::VectorXd& x) {
  int n = 0;
  for (const auto& t : d.faces)
    n += core::orient2d_sign(x.segment<2>(2 * t[0]), x.segment<2>(2 * t[1]), x.segment<2>(2 * t[2])) <= 0;
  return n;
}

std::vector<double> angle_sums_of(const DiskProblem& d, const Eigen::VectorXd& x) {
  std::vector<double> sum(d.mesh.num_vertices(), 0.0);
  for (const auto& t : d.faces)
    for (int c = 0; c < 3; ++c) {
      const Vector2d p0 = x.segment<2>(2 * t[c]);
      const Vector2d e1 = x.segment<2>(2 * t[(c + 1) % 3]) - p0, e2 = x.segment<2>(2 * t[(c + 2) % 3]) - p0;
      sum[t[c]] += std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
    }
  return sum;
}

// Boundary fixed; interior points randomly displaced by `amplitude` (in disk radii); with
// `aligned_pairs` some interior pairs share their u coordinate (a linear constraint like alignment).
void run_random_tangle(unsigned seed, int rings, double amplitude, int aligned_pairs, int* flips_before) {
  const DiskProblem d = make_disk_problem(rings);
  const int np = d.mesh.num_vertices();
  core::VariableReducer red(2 * np);
  for (int v = 0; v < np; ++v)
    if (d.boundary[v])
      for (int k = 0; k < 2; ++k) red.fix_variable(2 * v + k, d.mesh.vertices(v, k));
  std::mt19937 rng(seed);
  std::vector<int> interior;
  for (int v = 0; v < np; ++v)
    if (!d.boundary[v]) interior.push_back(v);
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < aligned_pairs; ++i) {
    const int a = interior[rng() % interior.size()], b = interior[rng() % interior.size()];
    if (a == b) continue;
    if (red.add_equality({{2 * a, 1.0}, {2 * b, -1.0}}, 0.0).status == core::RowStatus::eliminated)
      pairs.push_back({a, b});
  }
  Eigen::SparseMatrix<double> t;
  Eigen::VectorXd x0;
  red.build(t, x0);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  Eigen::VectorXd y(t.cols());
  for (int i = 0; i < y.size(); ++i) y[i] = u(rng);  // random tangle of the free variables
  UntangleMesh um = make_untangle_mesh(d.faces, np, d.reference);
  // Angle-sum guard: every vertex must end with the angle sum of the flat disk (2 pi inside, the
  // fixed boundary polygon's angle on the boundary).
  Eigen::VectorXd xref(2 * np);
  for (int v = 0; v < np; ++v) xref.segment<2>(2 * v) = d.mesh.vertices.row(v).head<2>().transpose();
  um.corner_vertex.resize(3 * d.faces.size());
  for (size_t f = 0; f < d.faces.size(); ++f)
    for (int c = 0; c < 3; ++c) um.corner_vertex[3 * f + c] = d.faces[f][c];
  um.vertex_expected_sum = angle_sums_of(d, xref);
  *flips_before = count_non_positive(d, t * y + x0);
  const UntangleReport rep = untangle(um, t, x0, y, {});
  EXPECT_EQ(rep.wrong_angle_sums_after, 0) << rep.summary();
  {
    const std::vector<double> sums = angle_sums_of(d, t * y + x0);
    double worst = 0.0;
    for (int v = 0; v < np; ++v) worst = std::max(worst, std::abs(sums[v] - um.vertex_expected_sum[v]));
    EXPECT_LT(worst, 1e-9) << "every vertex keeps its flat-disk angle sum";
  }
  const Eigen::VectorXd x = t * y + x0;
  EXPECT_EQ(rep.flips_before, *flips_before);
  EXPECT_EQ(count_non_positive(d, x), 0) << rep.summary();
  std::printf("%s\n", rep.summary().c_str());
  EXPECT_EQ(rep.flips_after, 0);
  EXPECT_GT(rep.min_det_after, 0.0);
  double max_boundary = 0.0, max_pair = 0.0;
  for (int v = 0; v < np; ++v)
    if (d.boundary[v])
      for (int k = 0; k < 2; ++k) max_boundary = std::max(max_boundary, std::abs(x[2 * v + k] - d.mesh.vertices(v, k)));
  for (const auto& [a, b] : pairs) max_pair = std::max(max_pair, std::abs(x[2 * a] - x[2 * b]));
  EXPECT_LE(max_boundary, 1e-12);
  EXPECT_LE(max_pair, 1e-12);
}

TEST(Untangle, RandomTanglesOfADiskWithFixedBoundary) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    int flips = 0;
    run_random_tangle(seed, 6, 0.8, 0, &flips);
    EXPECT_GT(flips, 20) << "seed " << seed << ": the tangle must fold many triangles";
  }
}

TEST(Untangle, RandomTanglesKeepLinearConstraintsExact) {
  for (unsigned seed = 11; seed <= 13; ++seed) {
    int flips = 0;
    run_random_tangle(seed, 7, 0.5, 6, &flips);
    EXPECT_GT(flips, 20) << "seed " << seed;
  }
}

TEST(Untangle, LocalFoldIsFixedInTheFirstRing) {
  // One interior point pushed across its neighbours: the ring-2 pass fixes it, the rest stays put.
  const DiskProblem d = make_disk_problem(8);
  const int np = d.mesh.num_vertices();
  core::VariableReducer red(2 * np);
  for (int v = 0; v < np; ++v)
    if (d.boundary[v])
      for (int k = 0; k < 2; ++k) red.fix_variable(2 * v + k, d.mesh.vertices(v, k));
  Eigen::SparseMatrix<double> t;
  Eigen::VectorXd x0;
  red.build(t, x0);
  Eigen::VectorXd y(t.cols());
  const std::vector<int> free = red.free_variables();
  for (size_t j = 0; j < free.size(); ++j) y[j] = d.mesh.vertices(free[j] / 2, free[j] % 2);
  y[0] += 0.4;  // vertex 0 (centre) x coordinate: crosses the first ring (radius 1/8)
  const UntangleMesh um = make_untangle_mesh(d.faces, np, d.reference);
  const UntangleReport rep = untangle(um, t, x0, y, {});
  EXPECT_GT(rep.flips_before, 0);
  EXPECT_EQ(rep.flips_after, 0) << rep.summary();
  ASSERT_FALSE(rep.passes.empty());
  EXPECT_EQ(rep.passes.front().region, "ring 2");
  EXPECT_EQ(rep.passes.size(), 1u) << rep.summary();
  EXPECT_LT(rep.passes.front().active_faces, d.mesh.num_faces());
}

TEST(Untangle, FaceWithoutFreedomIsReportedStuck) {
  // Triangle with all three points fixed on a line: nothing can fix it.
  std::vector<std::array<int, 3>> faces = {{0, 1, 2}};
  std::vector<std::array<Vector2d, 3>> ref = {{Vector2d(0, 0), Vector2d(1, 0), Vector2d(0, 1)}};
  core::VariableReducer red(6);
  const double pts[6] = {0, 0, 1, 0, 2, 0};
  for (int i = 0; i < 6; ++i) red.fix_variable(i, pts[i]);
  Eigen::SparseMatrix<double> t;
  Eigen::VectorXd x0;
  red.build(t, x0);
  Eigen::VectorXd y(0);
  const UntangleReport rep = untangle(make_untangle_mesh(faces, 3, ref), t, x0, y, {});
  EXPECT_EQ(rep.flips_before, 1);
  EXPECT_EQ(rep.flips_after, 1);
  EXPECT_EQ(rep.stuck_faces, 1);
  EXPECT_TRUE(rep.passes.empty());
}

}  // namespace
}  // namespace rsp::quantize

// Retry schedule of the quantize stage (quantize/retry_schedule.cpp, issue 5): the fold-cluster rule
// quantize.retry_max_fold_clusters skips the same-scale retries of a scale whose plain attempt leaves
// more clusters of non-positive faces than allowed, and the cluster count it uses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/halfedge.h"
#include "quantize/igm_validity.h"
#include "quantize/quantize.h"
#include "quantize/rounding_attempt.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

// Two feature lines 0.3 units apart in a 10 x 10 grid at uv scale 1 (as test_scale_time_cap.cpp): the
// plain rounding of the first scale collapses the strip between them (a few clusters of non-positive
// faces); its local repair retry is valid; the plain rounding is valid some scale steps later.
SeamlessMap thin_strip() { return testing::make_thin_strip_seamless_map(); }

QuantizeOptions strip_options() {
  QuantizeOptions o;
  o.uv_scale = 1.0;
  o.max_scale_steps = 6;
  return o;
}

// Brute-force oracle: flood fill over the faces of the set, neighbours = faces sharing a vertex.
int clusters_by_flood_fill(const core::HalfedgeMesh& topo, const std::vector<int>& faces) {
  std::vector<std::set<int>> verts(faces.size());
  for (size_t i = 0; i < faces.size(); ++i)
    for (int c = 0; c < 3; ++c) verts[i].insert(topo.from(3 * faces[i] + c));
  std::vector<char> seen(faces.size(), 0);
  int n = 0;
  for (size_t s = 0; s < faces.size(); ++s) {
    if (seen[s]) continue;
    ++n;
    std::vector<size_t> stack = {s};
    seen[s] = 1;
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      for (size_t j = 0; j < faces.size(); ++j) {
        if (seen[j]) continue;
        bool share = false;
        for (const int v : verts[i]) share |= verts[j].count(v) > 0;
        if (share) seen[j] = 1, stack.push_back(j);
      }
    }
  }
  return n;
}

TEST(QuantizeRetrySchedule, FaceClustersMatchAFloodFillOverSharedVertices) {
  const SeamlessMap m = testing::make_grid_seamless_map(12, 12, 1.0, 1.0, 1.0);
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  EXPECT_EQ(detail::count_face_clusters(topo, {}), 0);
  EXPECT_EQ(detail::count_face_clusters(topo, {0}), 1);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<int> faces;
    for (int f = 0; f < topo.num_faces(); ++f)
      if (rng() % 9 == 0) faces.push_back(f);
    const int expected = clusters_by_flood_fill(topo, faces);
    EXPECT_EQ(detail::count_face_clusters(topo, faces), expected) << "trial " << trial;
  }
}

// At or above the plain attempt's cluster count the rule changes nothing: the result equals the
// default (-1, always retry) run.
TEST(QuantizeRetrySchedule, ThresholdAtOrAboveTheClustersKeepsTheRetries) {
  const SeamlessMap m = thin_strip();
  QuantizeOptions o = strip_options();
  const QuantizeResult always = quantize_seamless_map(m, o);
  ASSERT_TRUE(always.validity.valid);
  ASSERT_EQ(always.report.scale_steps, 0);  // the retry repairs the first scale
  const int clusters = always.report.attempts[0].num_first_clusters;
  ASSERT_GE(clusters, 1);  // the plain attempt left the collapsed strip
  EXPECT_GE(always.report.attempts[0].num_first_non_positive, clusters);
  o.retry_max_fold_clusters = clusters;
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid);
  EXPECT_EQ(r.report.scale_steps, 0);
  EXPECT_EQ(r.report.expected_quads, always.report.expected_quads);
  EXPECT_EQ(r.igm.corner_uv, always.igm.corner_uv);
}

// Below it the first scale's retries are skipped: the same outcome as a scale time cap that stops
// every retry (max_seconds_per_scale), with the rule named in the attempt's outcome.
TEST(QuantizeRetrySchedule, ThresholdBelowTheClustersSkipsToTheNextScale) {
  const SeamlessMap m = thin_strip();
  QuantizeOptions capped = strip_options();
  capped.max_seconds_per_scale = 1e-9;
  const QuantizeResult no_retries = quantize_seamless_map(m, capped);
  ASSERT_TRUE(no_retries.validity.valid);
  ASSERT_GT(no_retries.report.scale_steps, 0);

  QuantizeOptions o = strip_options();
  const int clusters = quantize_seamless_map(m, o).report.attempts[0].num_first_clusters;
  ASSERT_GE(clusters, 1);
  o.retry_max_fold_clusters = clusters - 1;  // one below: the first scale grows
  const QuantizeResult one_below = quantize_seamless_map(m, o);
  ASSERT_TRUE(one_below.validity.valid);
  EXPECT_GE(one_below.report.scale_steps, 1);
  EXPECT_NE(one_below.report.attempts[0].outcome.find("quantize.retry_max_fold_clusters"), std::string::npos);
  o.retry_max_fold_clusters = 0;  // every scale with a fold skips its retries, as the spent time cap
  const QuantizeResult r = quantize_seamless_map(m, o);
  ASSERT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_TRUE(check_integer_grid_map(r.igm, 1e-6, o.accept_collinear_faces).valid);
  EXPECT_EQ(r.report.scale_steps, no_retries.report.scale_steps);
  EXPECT_EQ(r.report.expected_quads, no_retries.report.expected_quads);
  EXPECT_EQ(r.igm.corner_uv, no_retries.igm.corner_uv);
  for (int s = 0; s < r.report.scale_steps; ++s) {
    EXPECT_FALSE(r.report.attempts[s].valid);
    EXPECT_NE(r.report.attempts[s].outcome.find("quantize.retry_max_fold_clusters"), std::string::npos)
        << r.report.attempts[s].outcome;
  }
}

}  // namespace
}  // namespace rsp::quantize

// Convergence study like paper Fig. 24 (issue 4; paper 6.3): the full chain on three Loop
// subdivision levels of the shared decimated knight (1k, 4k, 16k faces; smooth, no sharp features).
// Every Fig. 24 measure must fall from level to level with a fitted log-log slope >= 0.8 against the
// mean edge length, with zero flips at every level.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/mesh_io.h"
#include "stages/integrate/refinement_study.h"

namespace rsp::stages {
namespace {

TEST(Fig24Convergence, KnightUnderLoopSubdivision) {
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/decimated-knight.off";
  if (!std::ifstream(path)) GTEST_SKIP() << "shared mesh missing: " << path;
  RefinementStudyOptions opt;
  opt.first_level = 0;
  opt.last_level = 2;
  const std::vector<RefinementLevel> levels = refinement_study(core::read_mesh(path), opt);
  std::printf("%s", format_refinement_table(levels).c_str());
  ASSERT_EQ(levels.size(), 3u);
  for (size_t k = 0; k < levels.size(); ++k) {
    const RefinementLevel& l = levels[k];
    EXPECT_TRUE(l.rsp_converged) << "level " << l.level;
    EXPECT_EQ(l.faces, 1000 << (2 * k));
    EXPECT_EQ(l.report.flipped_triangles, 0) << "level " << l.level;
    EXPECT_EQ(l.report.degenerate_triangles, 0) << "level " << l.level;
    EXPECT_LE(l.report.seam_residual, 1e-12);
    if (k == 0) continue;
    const RefinementLevel& p = levels[k - 1];
    EXPECT_NEAR(l.mean_edge_length / p.mean_edge_length, 0.5, 0.05);  // Loop halves h
    for (const std::string& name : fig24_metric_names())
      EXPECT_LT(level_metric(l, name), level_metric(p, name)) << name << " at level " << l.level;
  }
  // Measured (2026-12-14): non-orthogonality l2 0.88, integration error 0.94, angle deviation 1.05,
  // scale deviation 1.10, stretch deviation 0.88, non-orthogonality mean 1.07.
  for (const char* name : {"nonorthogonality_l2_deg", "integration_error_l2", "angle_deviation_l2_deg",
                           "scale_deviation_l2", "stretch_deviation_l2", "nonorthogonality_mean_deg"})
    EXPECT_GE(fitted_slope(levels, name), 0.8) << name;
}

}  // namespace
}  // namespace rsp::stages

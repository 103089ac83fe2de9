#include "tests/support/extract_smooth_cases.h"

#include <cmath>

#include "tests/support/igm_generators.h"

namespace rsp::testing {

quantize::IntegerGridMap make_warped_planar_igm(int n_mesh, int scale, double amplitude) {
  quantize::IntegerGridMap igm = make_planar_grid_igm(n_mesh, scale, 0.0);
  for (int f = 0; f < igm.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = igm.mesh.triangles(f, c);
      const double x = igm.mesh.vertices(v, 0), y = igm.mesh.vertices(v, 1);
      const double w = amplitude * std::sin(M_PI * x) * std::sin(M_PI * y);
      igm.corner_uv[3 * f + c] = scale * Eigen::Vector2d(x + w, y + w);
    }
  compute_transitions_from_uv(igm);
  return igm;
}

quantize::IntegerGridMap make_warped_bent_igm(int n_mesh, int scale, double amplitude, double bend) {
  quantize::IntegerGridMap igm = make_warped_planar_igm(n_mesh, scale, amplitude);
  for (int v = 0; v < igm.mesh.num_vertices(); ++v) igm.mesh.vertices(v, 2) = bend * igm.mesh.vertices(v, 0) * igm.mesh.vertices(v, 0);
  return igm;
}

}  // namespace rsp::testing

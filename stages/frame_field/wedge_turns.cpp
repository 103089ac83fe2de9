#include "stages/frame_field/wedge_turns.h"

#include <cmath>

namespace rsp::stages {

int sector_quarter_turns(const core::HalfedgeMesh& topo, const FrameField& field, const FeatureSector& sector) {
  double turn = 0.0;  // R: + if h0 lies in the face before the crossing (RSP_MATH 3.4 ring walk)
  for (size_t j = 0; j + 1 < sector.corners.size(); ++j) {
    const int hin = core::HalfedgeMesh::prev(sector.corners[j]);
    turn += topo.edge_sign(hin) * field.edge_omega0[topo.edge(hin)];
  }
  return static_cast<int>(std::lround((sector.angle - turn) / (0.5 * M_PI)));
}

int prescribe_sector_turn(const core::Geometry& geom, const FeatureSector& sector, int q,
                          std::vector<double>& target) {
  const int n = static_cast<int>(sector.corners.size());
  if (n < 3 || sector.angle <= 0.0) return 0;
  const double rate = q * (M_PI / 2) / sector.angle;
  double phi = geom.corner_angle[sector.corners[0]];
  int written = 0;
  for (int j = 1; j + 1 < n; ++j) {
    const int c = sector.corners[j], f = core::HalfedgeMesh::face(c);
    const double half = 0.5 * geom.corner_angle[c];
    if (std::isnan(target[f])) {
      target[f] = geom.halfedge_angle[c] + half - rate * (phi + half);  // ray(phi_mid) - rate phi_mid
      ++written;
    }
    phi += geom.corner_angle[c];
  }
  return written;
}

WedgeTurnReport add_wedge_turn_targets(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                       const std::vector<char>& edge_constrained, double max_angle_deg,
                                       std::vector<double>& target) {
  WedgeTurnReport rep;
  if (edge_constrained.empty() || max_angle_deg <= 0.0) return rep;
  for (const FeatureSector& s : feature_sectors(topo, geom.corner_angle, edge_constrained)) {
    if (s.angle >= max_angle_deg * M_PI / 180.0) continue;
    ++rep.num_narrow_sectors;
    const int written = prescribe_sector_turn(geom, s, 1, target);
    if (s.corners.size() < 3 && rep.first_untreated_vertex < 0) rep.first_untreated_vertex = s.vertex;
    rep.num_prescribed_faces += written;
    rep.num_turned_sectors += written > 0;
  }
  return rep;
}

}  // namespace rsp::stages

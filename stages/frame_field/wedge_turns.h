// Sectors between constrained edges (issue 4, fandisk / MAMBO flips). At a vertex, consecutive
// constrained edges bound sectors of 3D angle alpha. The integrated map gives a sector the uv angle
// alpha - R, R the turn of the cross field relative to parallel transport across the sector (the sum
// of the matched rotations omega0 of its inner edges); a valid integer-grid map needs q quarter
// turns, q >= 1. The smoothest cross field matches a sector narrower than 45 deg with q = 0 (the
// field turns with the edges, R = alpha): both edges get one axis and the sector collapses in uv
// (flips, no valid map); wider sectors can get a q far from alpha / 90 deg.
// The fix: prescribe the cross on the sector's inner faces (between its two aligned faces) to turn
// uniformly by alpha - q 90 deg: at angular position phi it points along ray(phi) rotated by
// -q 90 deg phi / alpha. The matching then gives the sector q quarter turns; the vertex index moves
// by the change of q / 4 and the smoothest field outside places the compensating cones. Needs >= 3
// faces in the sector so every matched step stays below 45 deg: features' refinement splits narrow
// sectors into >= 4.
#pragma once
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/features/feature_sectors.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

// Quarter turns q = round((alpha - R) / 90 deg) the matched reference frame gives a sector.
int sector_quarter_turns(const core::HalfedgeMesh& topology, const FrameField& field, const FeatureSector& sector);

// Writes the turning cross (face-basis angle) for q quarter turns into target[f] of the sector's
// inner faces whose target is still NaN; returns how many were written.
int prescribe_sector_turn(const core::Geometry& geometry, const FeatureSector& sector, int q,
                          std::vector<double>& target);

struct WedgeTurnReport {
  int num_narrow_sectors = 0;     // sectors with angle < the threshold
  int num_turned_sectors = 0;     // of those, with inner faces that got a prescribed cross
  int num_prescribed_faces = 0;   // inner faces with a prescribed cross
  int first_untreated_vertex = -1;  // a narrow sector with fewer than 3 faces (no inner faces)
};

// Prescribes q = 1 on every sector narrower than max_angle_deg (<= 0 disables). target has #F entries.
WedgeTurnReport add_wedge_turn_targets(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                       const std::vector<char>& edge_constrained, double max_angle_deg,
                                       std::vector<double>& target);

}  // namespace rsp::stages

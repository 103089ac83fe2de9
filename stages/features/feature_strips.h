// Narrow converging strips between feature curves (issue 8, features.remesh = auto, second trigger).
// A *rung* is a free interior edge whose two end points lie on constrained networks of at least
// kStripMinNetworkEdges edges and are more than kStripCurveSteps constrained edges apart along the
// curves (or on curves that are not connected within that many steps): the triangles on it span a one-triangle-wide gap between two curves. It
// is *narrow* when its length is at most max_gap times the mean length of the constrained edges at its
// two end points, and *converges* when the two curves' lines meet at angle_deg or more there (the
// smallest angle between a constrained edge at one end and one at the other end). Narrow converging rungs that share a triangle
// form a *run*. A long run of converging rungs is a strip whose frames must turn by that angle across
// one triangle with no interior vertex to absorb it: after the refinement only midpoint vertices of
// valence 4-5 lie in it, and the rsp solve stalls there (MAMBO M4, mambo_S1_evocube; measured values
// in FeaturesOptions::remesh_trigger_strip_rungs).
#pragma once
#include <vector>

#include "core/halfedge.h"
#include "core/mesh.h"

namespace rsp::stages {

constexpr int kStripCurveSteps = 6;  // end points this close along the curves are a corner, not a strip
constexpr int kStripMinNetworkEdges = 2 * kStripCurveSteps;  // both end points' constrained networks have this many edges

struct StripStats {
  int rungs = 0;             // rungs (any angle)
  int converging_rungs = 0;  // narrow rungs with curve angle >= angle_deg
  int longest_run = 0;       // narrow converging rungs in the largest run
  double longest_run_max_angle_deg = 0.0;  // largest curve angle in that run
};

// mesh / topo: the mesh the refinement runs on; edge_constrained: #E flags of topo's edges.
StripStats narrow_strip_stats(const core::Mesh& mesh, const core::HalfedgeMesh& topo,
                              const std::vector<char>& edge_constrained, double angle_deg, double max_gap);

}  // namespace rsp::stages

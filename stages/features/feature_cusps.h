// Cusp corners of feature curves (issue 8): see feature_cusps.cpp.
#pragma once
#include <vector>

#include "core/mesh.h"

namespace rsp::stages {

// Unflags constrained edges at cusps: wherever two consecutive constrained edges around a vertex
// bound a sector (run of faces) whose angle at the vertex is below cusp_angle_deg, one of the two is
// unflagged: not a protected one (boundary, user), else the shorter. drop_branch: the edge and the
// curve beyond it up to the next junction or curve end are unflagged (vertices with exactly two
// constrained edges are passed; protected edges stop it), the shorter branch of the two. Else trim_width > 0
// at a hairpin (a cusp vertex with exactly two constrained edges): the chain goes on (same rule) only while
// its far vertex is closer than trim_width mean constrained-edge lengths to the other curve, so the curve
// end left behind faces a sliver at least that wide. trim_junctions: the same at a junction cusp (3+
// constrained edges), but only if the chain gets that far before a junction or curve end (else the cusp
// edge alone: a trim that stops short leaves an end facing the same sliver, S26).
// constrained: #E of core::HalfedgeMesh(mesh), modified in place; protect: #E. cusp_angle_deg <= 0 disables.
// Returns the number of unflagged edges.
int drop_cusp_edges(const core::Mesh& mesh, std::vector<char>& constrained, const std::vector<char>& protect,
                    double cusp_angle_deg, bool drop_branch = false, double trim_width = 0.0,
                    bool trim_junctions = true);

}  // namespace rsp::stages

// Adapter: the `integrate` artifact (stages/integrate/integrate.h) -> quantize input.
#pragma once
#include <vector>

#include "core/mesh.h"
#include "quantize/seamless_map.h"
#include "stages/frame_field/frame_field.h"
#include "stages/integrate/integrate.h"

namespace rsp::quantize {

// mesh: the FeatureMesh mesh the parameterization lives on; edge_constrained: #E feature+boundary
// flags (FeatureMesh::edge_constrained); cone indices from FrameField::vertex_index (x4, rounded).
// Throws Error(bad_input_data) on size mismatches or a cone index that is not a multiple of 1/4.
SeamlessMap seamless_map_from_integrate(const core::Mesh& mesh, const stages::Parameterization& param,
                                        const std::vector<char>& edge_constrained,
                                        const stages::FrameField& field);

}  // namespace rsp::quantize

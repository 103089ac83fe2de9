// Curvature-aligned cross field (paper 6.4.2): principal directions per Cohen-Steiner & Morvan 2003,
// made a cross field (4th power) and smoothed by curvature-dependent diffusion with the connection
// Laplacian (connection_laplacian.h); plus the target aspect ratio v0 = 1/2 log|k1/k2| per vertex.
//
// Shape tensor (Cohen-Steiner & Morvan 2003): T(B) = 1/|B| sum_e beta_e |e n B| e_hat e_hat^T, with
// beta_e the signed dihedral angle. Per face, B = the face and its (up to) 3 neighbours, all 9 of
// their edges counted with full length (the paper's stencil "nine edges from four triangles"),
// |B| = sum over those edges of a third of their two faces' areas (so a cylinder of radius 1 gives k = 1).
// Per vertex, the area-weighted mean of the incident face tensors. T has eigenvalue k along the
// direction *orthogonal* to the principal direction of curvature k (a crease has its curvature
// across the edge), so the principal direction of k is J (eigenvector of k).
#pragma once
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

struct CurvatureFieldOptions {
  double diffusion_time = 1e-3;    // t of the implicit step (M_a + t A) z = M_a z0, relative to the
                                   // total area; M_a = diag(A_f (|K_f| + eps)) gives the diffusion
                                   // rate a = 1/(|K| + eps) of paper 6.4.2
  double gaussian_epsilon = 1e-3;  // eps above; K is measured on the mesh scaled to total area 1
  double aspect_epsilon = 0.05;    // r = (|k_max| + e) / (|k_min| + e) with curvatures measured at
                                   // total area 1 (k * sqrt(area)): a flat region gets r -> 1
  double max_aspect_ratio = 10.0;  // clamp of r (k_min = 0 on a cylinder would give r = inf);
                                   // |v0| <= 1/2 log(max_aspect_ratio)
};

struct PrincipalCurvatures {
  std::vector<double> face_cross_angle;  // #F: face-basis angle of a principal direction (mod pi/2)
  std::vector<double> face_anisotropy;   // #F: |k+ - k-| / (|k+| + |k-| + e) in [0, 1] (0: umbilic)
  std::vector<double> face_kmax, face_kmin;      // #F: signed, |kmax| >= |kmin|
  std::vector<double> vertex_kmax, vertex_kmin;  // #V: signed, |kmax| >= |kmin|
  std::vector<core::Vec3> face_max_direction;    // #F: unit tangent, principal direction of kmax
  std::vector<core::Vec3> vertex_max_direction;  // #V: unit tangent, principal direction of kmax
};

// mesh / topology / geometry of the same surface. aspect_epsilon as in CurvatureFieldOptions
// (only used for face_anisotropy).
PrincipalCurvatures principal_curvatures(const core::Mesh& mesh, const core::HalfedgeMesh& topology,
                                         const core::Geometry& geometry, double aspect_epsilon = 0.05);

struct CurvatureFieldReport {
  int num_fixed_faces = 0;
  double mean_anisotropy = 0.0;  // area-weighted mean of face_anisotropy
  double energy = 0.0;           // cross_field_energy of the result
};

// Returns xi_f (#F). Faces next to a constrained edge are fixed to it (as in smoothest_cross_field).
std::vector<double> curvature_cross_field(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                          const PrincipalCurvatures& curvatures,
                                          const std::vector<char>& edge_constrained,
                                          const CurvatureFieldOptions& options = {},
                                          CurvatureFieldReport* report = nullptr);

// v0 per vertex in the sign convention of the solver's v (corner value s_c v0_i is the target at
// corner c, RSP_MATH 3.4): |v0| = 1/2 log r with r as in CurvatureFieldOptions, positive when X1 of
// the frame (face_angle) runs along the kmax direction, so that elements are shorter across the
// strongly curved direction (mu_h = l (a <X1, e>, b <X2, e>), a / b = e^{2v}, RSP_MATH 6.1).
// The sign is the majority over the vertex's corners of s_c cos(2 (phi_f - angle of kmax dir)).
std::vector<double> curvature_aspect_targets(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                             const PrincipalCurvatures& curvatures, const FrameField& field,
                                             const CurvatureFieldOptions& options = {});

}  // namespace rsp::stages

// Stage `integrate`: recover the map f from (u, v, theta) by a cotan-weighted least-squares Poisson
// solve on the cut mesh, exactly seamless across the cut (RSP_MATH 6.1, 6.3; QUANTIZE_EXTRACT 4.4).
//   min  sum_h w_h | f_to(h) - f_from(h) - mu_h |^2                        (w_h = 1/2 cot opposite)
//   s.t. every cut edge e (h0: i->j in f0, h1 in f1, jump k_e):
//          f1_j - f1_i = R(-k_e pi/2) (f0_j - f0_i)                     (rotational seamlessness)
//        every constrained (feature / boundary) edge: the edge vector component across its axis is 0
//        gauge: the copy of corner 0 at the origin.
// Constraints are eliminated exactly with core::VariableReducer (x = T y + x0, O(1) terms per
// expression, arc translations t_a kept free); rows whose elimination would fill T beyond
// IntegrateOptions::fill_limit / retry_fill_limit (translation closures at branch nodes of the cut)
// are kept as constraints D y = e (solve_constrained_spd: Schur complement or KKT, refined), else the
// SPD system T^T K T y = T^T (g - K x0) is solved. Seams hold to round-off (~1e-16 x the uv extent).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/variable_reducer.h"
#include "stages/cut/cut_graph.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::stages {

// Per-triangle form of the least-squares energy (RSP_MATH 6.3; see integrate.cpp).
enum class IntegrateEnergy {
  // sum_h w_h |df_h - mu_h|^2, w_h = 1/2 cot opposite, edge weights clamped at min_edge_weight.
  // Per face this is A |J - G_f|^2 + const with the cotan-weighted face target
  // G_f = (1/A) sum_h w_h mu_h e_h^T, which amplifies the non-closure of mu on obtuse triangles.
  halfedge_cotan,
  // sum_f A_f |J_f - G_f|^2 with G_f the least-squares fit of mu on the face's three edges
  // (G_f e_h = mu_h exactly when mu closes). Same matrix as halfedge_cotan without clamping (the
  // per-face forms are PSD for any triangle shape, negative cotans included).
  face_fit,
};

struct IntegrateOptions {
  bool align_constrained = true;        // hard alignment of feature / boundary edges to their axis
  double min_edge_weight = 1e-5;        // halfedge_cotan: cotan edge weights below this are clamped
                                        // (RSP_MATH pitfall 8)
  bool reject_forced_degenerate = true; // throw when alignment forces a triangle to zero area
  // Elimination fill bounds (integrate.cpp): rows over the limit are retried with retry_fill_limit,
  // then solved as constraints (solve_constrained_spd).
  core::FillLimit fill_limit{16, 4096};
  core::FillLimit retry_fill_limit{256, 1 << 18};
  int schur_max_rows = 160;             // more deferred rows: KKT (general LU) instead of Schur complement
  IntegrateEnergy energy = IntegrateEnergy::halfedge_cotan;  // (aggregate initializers in tests end here)
  // Flip reweighting (integrate.cpp): rounds, weight factor, edge weight floor and rings of faces
  // around each fold.
  int flip_reweight_rounds = 6;
  double flip_reweight_factor = 4.0;
  double flip_reweight_min_weight = 0.3;
  int flip_reweight_rings = 1;
};

struct Parameterization {
  std::vector<Eigen::Vector2d> corner_uv;   // #H (= 3 #F): uv of each corner (corner id = 3f + c)
  std::vector<Eigen::Vector2d> copy_uv;     // #copies of the cut
  std::vector<int> corner_copy;             // #H: copy id of each corner (from the cut)
  std::vector<int> halfedge_rotation;       // #H: r in 0..3, the chart of face(twin h) is
                                            //     R(r pi/2) uv(face h) + halfedge_translation[h]
                                            //     (0 off the cut and on the boundary)
  // Transitions across the cut, for quantization (QUANTIZE_EXTRACT 4.3-4.4, form B). Arc a of the
  // cut (cut.arcs[a]) has a left side, the faces of arc.halfedges[k], and a right side, their twins.
  // At every arc vertex v (arc.vertices), with copies c_left(v), c_right(v):
  //   copy_uv[c_right(v)] = R(arc_rotation[a] pi/2) copy_uv[c_left(v)] + arc_translation[a],
  // R(q pi/2) the ccw rotation by q quarter turns (arc_rotation[a] = (4 - arc.jump) % 4).
  std::vector<int> arc_rotation;                  // #arcs, 0..3
  std::vector<Eigen::Vector2d> arc_translation;   // #arcs
  std::vector<Eigen::Vector2d> halfedge_translation;  // #H: t with uv(face twin h) = R(halfedge_rotation[h]
                                                      //     pi/2) uv(face h) + t on cut halfedges; 0 elsewhere
  std::vector<signed char> halfedge_axis;   // #H: constrained edges: 0 = iso-v line (along u),
                                            //     1 = iso-u line (along v); -1 free edges
  std::vector<Eigen::Vector2d> target_edge_vector;  // #H: mu_h (RSP_MATH 6.1)
  double uv_extent = 0.0;                   // max(width, height) of the uv bounding box
  double seam_residual = 0.0;               // max over cut edges |f1_j - f1_i - R (f0_j - f0_i)| / extent
  double translation_residual = 0.0;        // max over arc vertices |uv_right - R uv_left - t_a| / extent
  double alignment_residual = 0.0;          // max over aligned edges |cross-axis component| / extent
  double edge_vector_error = 0.0;           // sqrt(sum w |df - mu|^2 / sum w |mu|^2), w = max(1/2 cot, 0)
  int num_seam_rows = 0, num_alignment_rows = 0, num_redundant_rows = 0;
  int num_free_variables = 0;
  int num_deferred_rows = 0;                // rows solved as constraints D y = e instead of eliminated
  int num_refinement_steps = 0;             // iterative refinement steps of the final solve
  long reduced_nonzeros = 0;                // nonzeros of the reduced energy matrix T^T K T
  long reduction_nonzeros = 0;              // nonzeros of T (x = T y + x0)
  int max_expression_terms = 0;             // longest row of T (terms of one eliminated variable)
  int num_clamped_weights = 0;
  int flips_before_reweighting = 0;        // folded triangles of the plain least-squares map
  int flip_reweight_rounds = 0;             // reweighted solves done
  int num_negative_weights = 0;             // halfedges with cot(opposite) < 0 (obtuse triangles)
  // Vertices with a sector between two consecutive constrained edges whose target uv angle (from mu,
  // rounded to quarter turns) contradicts the two edges' alignment axes, or is below 45 deg (then
  // alignment squeezes it to zero width). Logged with the edges; flipped triangles follow.
  std::vector<int> collapsed_sector_vertices;
};

// mu_h = l_h (a_h cos eta_h, -b_h sin eta_h), a_h = exp((u_i + u_j + v_i^f + v_j^f)/2),
// b_h = exp((u_i + u_j - v_i^f - v_j^f)/2), eta_h = phi_f + theta_f - beta_h, corner values
// v^f = s_c v (RSP_MATH 6.1, corrected sign of the second component). #H vectors.
std::vector<Eigen::Vector2d> target_edge_vectors(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                                 const FrameField& field, const std::vector<double>& u,
                                                 const std::vector<double>& v, const std::vector<double>& theta);

// u, v: #V log scale factors; theta: #F frame rotation; edge_constrained: #E (empty = none).
// Throws Error(bad_input_data) on size mismatches and, when reject_forced_degenerate, if the
// alignment constraints force triangles to zero area (listing faces and edges), Error(stage_failed)
// if the reduced system is singular or constraints are inconsistent.
Parameterization integrate_parameterization(const core::HalfedgeMesh& topology, const core::Geometry& geometry,
                                            const FrameField& field, const std::vector<char>& edge_constrained,
                                            const CutGraph& cut, const std::vector<double>& u,
                                            const std::vector<double>& v, const std::vector<double>& theta,
                                            const IntegrateOptions& options = {});

// OBJ with v (3D), vt per corner, f v/vt, and constrained edges as `l` lines. Throws Error(io).
void write_parameterization_obj(const std::string& path, const core::Mesh& mesh, const core::HalfedgeMesh& topology,
                                const Parameterization& param, const std::vector<char>& edge_constrained);

}  // namespace rsp::stages

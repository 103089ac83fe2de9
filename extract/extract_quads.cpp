// Driver of stage `extract`: sanitize, grid vertices, tracing, faces by the left-turn rule, manifold
// assembly and final validation (design/QUANTIZE_EXTRACT.md 2.10, 6.5, 6.7, 8.1).
#include "extract/extract_quads.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "extract/cone_cells.h"
#include "extract/exact_predicates.h"
#include "extract/extraction_state.h"
#include "extract/fold_repair.h"
#include "extract/quad_metrics.h"
#include "extract/relax_collapsed.h"
#include "extract/untangle_quads.h"

namespace rsp::extract {
namespace {

using core::Error;
using core::ErrorCode;
using detail::ExtractionState;
using detail::GridVertexType;
using detail::TraceSignal;

struct Walk {
  std::vector<int> vertices;  // grid vertex ids in ccw order
  bool exterior = false;      // crossed a boundary gap: an output boundary loop, not a face
  std::string problem;        // non-empty: the walk did not close properly
};

std::string ids(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size() && i < 16; ++i) s += (i ? " " : "") + std::to_string(v[i]);
  return s + (v.size() > 16 ? " ...]" : "]");
}

// Left-turn rule (2.10): from the target, continue with the local edge clockwise of the reverse one.
// Output boundary loops can be long (one grid edge per boundary unit), so the only bound is the
// number of local edges: each is consumed at most once, so every walk terminates.
std::vector<Walk> walk_faces(ExtractionState& s) {
  std::vector<Walk> walks;
  size_t total_edges = 0;
  for (const auto& g : s.gv) total_edges += g.edges.size();
  for (int g0 = 0; g0 < static_cast<int>(s.gv.size()); ++g0)
    for (int k0 = 0; k0 < static_cast<int>(s.gv[g0].edges.size()); ++k0) {
      if (s.gv[g0].edges[k0].used) continue;
      Walk w;
      int g = g0, k = k0;
      while (true) {
        detail::LocalEdge& le = s.gv[g].edges[k];
        if (le.used) {
          w.problem = "runs into an edge already used by another face";
          break;
        }
        le.used = true;
        w.vertices.push_back(g);
        if (le.signal != TraceSignal::ok) {
          w.problem = "contains an untraced edge (" + le.message + ")";
          break;
        }
        const int ng = le.target, nk = le.target_edge;
        const int n = static_cast<int>(s.gv[ng].edges.size());
        if (nk == 0 && s.gv[ng].boundary) w.exterior = true;
        g = ng;
        k = (nk + n - 1) % n;
        if (g == g0 && k == k0) break;
        if (w.vertices.size() > total_edges) {
          w.problem = "does not close after " + std::to_string(total_edges) + " edges";
          break;
        }
      }
      walks.push_back(std::move(w));
    }
  return walks;
}

// Does the closed segment a-b hold an integer point (exact)?
bool closed_segment_has_integer_point(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double x0 = std::ceil(std::min(a.x(), b.x())), x1 = std::floor(std::max(a.x(), b.x()));
  const double y0 = std::ceil(std::min(a.y(), b.y())), y1 = std::floor(std::max(a.y(), b.y()));
  for (double x = x0; x <= x1; x += 1.0)
    for (double y = y0; y <= y1; y += 1.0)
      if (a == b ? (a.x() == x && a.y() == y) : orient2d(a, b, Eigen::Vector2d(x, y)) == 0) return true;
  return false;
}

}  // namespace


std::string ExtractReport::summary(bool with_rejected_faces) const {
  std::ostringstream os;
  os << "extract: uv triangles +" << num_faces_positive << " -" << num_faces_negative << " 0:" << num_faces_degenerate
     << ", max transition residual " << max_transition_residual << ", max sanitize shift " << max_corner_shift
     << ", snapped " << num_snapped << "\n";
  os << "extract: grid vertices face/edge/vertex " << grid_vertices_on_face << "/" << grid_vertices_on_edge << "/"
     << grid_vertices_on_vertex << ", local edges " << num_local_edges << ", trace steps " << num_trace_steps
     << ", traces through folds " << num_traces_through_folds;
  if (num_fold_regions_repaired > 0)
    os << ", fold regions re-triangulated " << num_fold_regions_repaired << " (" << num_fold_faces_replaced
       << " faces)";
  os << "\n";
  os << "extract: quads " << num_quads << " (uv area " << uv_area << "), walks " << num_walks << ", rejected faces "
     << num_faces_rejected << ", boundary loops in/out " << boundary_loops_input << "/" << num_output_boundary_loops
     << ", holes " << num_holes << ", chi in/out " << euler_input << "/" << euler_output << ", cones " << num_cones << ", cone valence mismatches "
     << cone_valence_mismatches << "\n";
  if (num_cone_cells_dissolved > 0)
    os << "extract: folded cells at valence-1 cones dissolved " << num_cone_cells_dissolved << "\n";
  if (num_inverted_quads > 0)
    os << "extract: inverted quads " << num_inverted_quads << " -> " << num_inverted_quads_after_fix
       << ", min scaled Jacobian " << min_scaled_jacobian << " -> " << min_scaled_jacobian_after_fix << " ("
       << fix_vertices_moved << " vertices moved, at most " << fix_max_displacement << ")\n";
  if (relax_seed_quads > 0)
    os << "extract: collapsed quads relaxed: " << relax_seed_quads << " seeds, " << relax_rings << " ring(s), min scaled Jacobian "
       << min_scaled_jacobian_before_relax << " -> " << min_scaled_jacobian_after_fix << " (" << relax_vertices_moved
       << " vertices moved, at most " << relax_max_displacement << ")\n";
  if (with_rejected_faces)
    for (const auto& r : rejected_faces) os << "extract: rejected face " << r << "\n";
  for (const auto& e : errors) os << "extract: error: " << e << "\n";
  return os.str();
}

namespace {

// quiet: throw on failure without logging or writing partial output (a repair may follow).
// owners: per output vertex (= grid vertex) the owning simplex (0 face, 1 edge, 2 vertex; id).
ExtractResult extract_impl(const quantize::IntegerGridMap& igm, const ExtractOptions& options, bool quiet,
                           std::vector<std::pair<int, int>>* owners) {
  ExtractResult result;
  ExtractReport& rep = result.report;
  ExtractionState s;
  s.igm = &igm;
  s.report = &rep;
  if (igm.mesh.num_faces() == 0) throw Error(ErrorCode::bad_input_data, "extract: the integer-grid map has no faces");
  s.topo = core::HalfedgeMesh(igm.mesh.triangles, igm.mesh.num_vertices());
  rep.euler_input = s.topo.euler_characteristic();
  rep.boundary_loops_input = s.topo.num_boundary_loops();

  SanitizeOptions so;
  so.transition_tolerance = options.transition_tolerance;
  so.snap_tolerance = options.snap_tolerance;
  s.map = sanitize_map(igm, s.topo, so);
  rep.num_faces_positive = s.map.num_positive;
  rep.num_faces_negative = s.map.num_negative;
  rep.num_faces_degenerate = s.map.num_degenerate;
  rep.max_transition_residual = s.map.max_transition_residual;
  rep.max_corner_shift = s.map.max_corner_shift;
  rep.num_snapped = s.map.num_snapped;
  rep.uv_area = s.map.uv_area;
  for (int v = 0; v < s.topo.num_vertices(); ++v)
    rep.num_cones += !s.topo.is_boundary_vertex(v) && igm.vertex_index_quarters[v] != 0;

  auto fail = [&](const std::vector<std::string>& errors, const std::vector<std::vector<int>>& partial_faces) {
    rep.errors = errors;
    if (quiet) throw Error(ErrorCode::stage_failed, "extract: no valid quad mesh: " + errors.front());
    std::string where;
    if (!options.failure_output_prefix.empty()) {
      core::MatX3d P(static_cast<int>(s.gv.size()), 3);
      for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) P.row(g) = s.gv[g].position.transpose();
      const std::string obj = options.failure_output_prefix + "_partial.obj";
      const std::string txt = options.failure_output_prefix + "_report.txt";
      write_polygon_obj(obj, P, partial_faces);
      std::ofstream os(txt);
      os << "status: failed\nstage: extract\n" << rep.summary();
      if (!os) throw Error(ErrorCode::io, "cannot write " + txt);
      where = " (partial mesh: " + obj + ", report: " + txt + ")";
    }
    std::string text = rep.summary(false);  // rejected faces were logged one by one already
    text.pop_back();
    core::log_error(text);
    std::string msg = "extract: no valid quad mesh: " + errors.front();
    if (errors.size() > 1) msg += " (and " + std::to_string(errors.size() - 1) + " more problems)";
    throw Error(ErrorCode::stage_failed, msg + where);
  };

  // Orientation census (6.5 step 1): folds fail only in strict mode. Degenerate (zero-area) uv
  // triangles are handled when they are collinear with three distinct corners (their grid points
  // belong to the line's edges and vertices); a triangle with two equal corners fails.
  std::vector<std::string> errors;
  for (int f = 0, reported = 0; f < igm.mesh.num_faces() && reported < 5; ++f) {
    if (s.map.face_orientation[f] != 0) continue;
    const auto &a = s.uv(3 * f), &b = s.uv(3 * f + 1), &c = s.uv(3 * f + 2);
    if ((a == b || b == c || c == a) && closed_segment_has_integer_point(a == b ? c : a, a == b ? a : b)) {
      ++reported;
      errors.push_back("degenerate uv triangle " + std::to_string(f) +
                       " has two equal corners (a zero-length uv edge) and touches a grid point; only collinear "
                       "degenerate triangles with distinct corners may hold grid points");
    }
  }
  if (s.map.num_negative > 0 && !options.allow_folds)
    errors.push_back("fold: " + std::to_string(s.map.num_negative) +
                     " uv triangles are negatively oriented (first: face " + std::to_string(s.map.first_negative) +
                     "); allow_folds is off");
  if (!errors.empty()) fail(errors, {});

  detail::generate_grid_vertices(s, options.allow_folds, errors);
  for (const auto& g : s.gv) {
    rep.grid_vertices_on_face += g.type == GridVertexType::on_face;
    rep.grid_vertices_on_edge += g.type == GridVertexType::on_edge;
    rep.grid_vertices_on_vertex += g.type == GridVertexType::on_vertex;
    rep.num_local_edges += static_cast<int>(g.edges.size());
  }
  if (s.gv.empty()) errors.push_back("the map contains no grid points (is the uv scaled to the grid?)");
  if (!errors.empty()) fail(errors, {});

  detail::trace_all(s, options.max_trace_steps, errors);
  const std::vector<Walk> walks = walk_faces(s);
  rep.num_walks = static_cast<int>(walks.size());

  // Manifold assembly (2.10): accept a face only if it is a quad with 4 distinct vertices whose
  // directed edges are all unused and whose undirected edges stay on at most two faces.
  std::vector<std::vector<int>> accepted;
  std::vector<std::array<int, 4>> folded;  // folded cells at valence-1 cones (cone_cells.h)
  auto is_valence1_cone = [&](int g) {
    return s.gv[g].type == GridVertexType::on_vertex && !s.gv[g].boundary && s.gv[g].expected_valence == 1;
  };
  std::set<std::pair<int, int>> directed;
  std::map<std::pair<int, int>, int> undirected;
  auto reject = [&](const Walk& w, const std::string& why) {
    ++rep.num_faces_rejected;
    const std::string line = "grid vertices " + ids(w.vertices) + ": " + why;
    if (rep.rejected_faces.size() < 50) rep.rejected_faces.push_back(line);
    if (!quiet) core::log_warn("extract: rejected face " + line);
  };
  for (const Walk& w : walks) {
    if (w.exterior && w.problem.empty()) {
      ++rep.num_output_boundary_loops;
      continue;
    }
    if (!w.problem.empty()) {
      reject(w, w.problem);
      continue;
    }
    const int n = static_cast<int>(w.vertices.size());
    if (n != 4) {
      reject(w, std::to_string(n) + "-gon, not a quad");
      continue;
    }
    std::set<int> distinct(w.vertices.begin(), w.vertices.end());
    if (static_cast<int>(distinct.size()) != 4) {
      const std::array<int, 4> w4 = {w.vertices[0], w.vertices[1], w.vertices[2], w.vertices[3]};
      const int apex = folded_cone_cell_apex(w4, is_valence1_cone);
      if (apex >= 0 && options.dissolve_folded_cone_cells) {
        folded.push_back(w4);
        continue;
      }
      reject(w, apex < 0 ? std::string("repeats a vertex")
                         : "repeats a vertex: folded cell at the valence-1 cone (index 3/4) on mesh vertex " +
                               std::to_string(s.gv[w4[apex]].simplex) + " (dissolve_folded_cone_cells is off)");
      continue;
    }
    bool ok = true;
    for (int i = 0; i < 4 && ok; ++i) {
      const int a = w.vertices[i], b = w.vertices[(i + 1) % 4];
      ok = !directed.count({a, b}) && undirected[{std::min(a, b), std::max(a, b)}] < 2;
    }
    if (!ok) {
      reject(w, "would make an edge non-manifold");
      continue;
    }
    for (int i = 0; i < 4; ++i) {
      const int a = w.vertices[i], b = w.vertices[(i + 1) % 4];
      directed.insert({a, b});
      ++undirected[{std::min(a, b), std::max(a, b)}];
    }
    accepted.push_back(w.vertices);
  }
  // Folded cone cells (QEx face split at the repeated vertex, cone_cells.h). Their cones and the
  // valence-2 vertices merged away leave the output; the other grid vertices keep their order.
  std::vector<int> out_id(s.gv.size());
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) out_id[g] = g;
  int num_out = static_cast<int>(s.gv.size());
  std::vector<int> takes_place_of(s.gv.size(), -1);  // grid vertex -> the dissolved cone it replaces
  if (!folded.empty()) {
    const ConeCellRepair cr = dissolve_folded_cone_cells(accepted, folded, is_valence1_cone, [&](int g) {
      return !s.gv[g].boundary &&
             !(s.gv[g].type == GridVertexType::on_vertex && igm.vertex_index_quarters[s.gv[g].simplex] != 0);
    });
    rep.num_cone_cells_dissolved = cr.cells_dissolved;
    for (const auto& p : cr.problems) errors.push_back("folded cone cell: " + p);
    std::vector<char> removed(s.gv.size(), 0);
    for (int g : cr.removed_vertices) removed[g] = 1;
    for (const auto& [y, c] : cr.moved_to_cone) takes_place_of[y] = c;
    if (!quiet)
      for (int g : cr.removed_vertices)
        core::log_warn("extract: valence-1 cone (index 3/4) at mesh vertex " + std::to_string(s.gv[g].simplex) +
                       ": its folded grid cell is dissolved (QEx face split), the glued corner takes the cone's "
                       "place with valence 2; one quad less than the uv area");
    num_out = 0;
    for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) out_id[g] = removed[g] ? -1 : num_out++;
  }
  if (rep.num_faces_rejected > 0)
    errors.push_back(std::to_string(rep.num_faces_rejected) + " faces rejected (first: " +
                     rep.rejected_faces.front() + ")");

  QuadMesh& qm = result.mesh;
  qm.vertices.resize(num_out, 3);
  qm.vertex_source.assign(num_out, -1);
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) {
    if (out_id[g] < 0) continue;
    const int src = takes_place_of[g] >= 0 ? takes_place_of[g] : g;
    qm.vertices.row(out_id[g]) = s.gv[src].position.transpose();
    if (s.gv[src].type == GridVertexType::on_vertex) qm.vertex_source[out_id[g]] = s.gv[src].simplex;
  }
  for (const auto& f : accepted) qm.quads.push_back({out_id[f[0]], out_id[f[1]], out_id[f[2]], out_id[f[3]]});
  std::set<std::pair<int, int>> feature;
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g)
    for (const auto& le : s.gv[g].edges) {
      if (le.signal != TraceSignal::ok || !le.feature || out_id[g] < 0 || out_id[le.target] < 0) continue;
      const int a = out_id[g], b = out_id[le.target];
      feature.insert({std::min(a, b), std::max(a, b)});
    }
  for (const auto& e : feature) qm.feature_edges.push_back({e.first, e.second});
  rep.num_quads = qm.num_quads();

  // Final validation (6.7, 8.1).
  const QuadMeshCheck check = check_quad_mesh(qm);
  rep.euler_output = check.euler_characteristic;
  if (!check.is_valid_quad_mesh() || check.num_isolated_vertices > 0)
    errors.push_back("output is not a valid quad mesh: " + check.summary());
  if (check.euler_characteristic != rep.euler_input)
    errors.push_back("Euler characteristic changed: input " + std::to_string(rep.euler_input) + ", output " +
                     std::to_string(check.euler_characteristic));
  // Hole detection (7 level 4, 8.1): an output boundary loop with a vertex that is not on the input
  // boundary is a hole left by rejected or untraced faces.
  {
    std::vector<std::vector<int>> faces;
    for (const auto& f : accepted) faces.push_back(f);
    std::string first;
    for (const auto& loop : boundary_vertex_loops(faces)) {
      bool on_input_boundary = true;
      for (int g : loop) on_input_boundary = on_input_boundary && s.gv[g].boundary;
      if (on_input_boundary) continue;
      if (rep.num_holes++ == 0) first = std::to_string(loop.size()) + " edges through grid vertices " + ids(loop);
    }
    if (rep.num_holes > 0)
      errors.push_back(std::to_string(rep.num_holes) + " holes (output boundary loops off the input boundary; first: " +
                       first + ")");
  }
  if (check.num_boundary_loops != rep.boundary_loops_input)
    errors.push_back("boundary loops: input " + std::to_string(rep.boundary_loops_input) + ", output " +
                     std::to_string(check.num_boundary_loops) + (rep.num_holes > 0 ? " (holes)" : ""));
  // #quads = uv area, less the cells removed at valence-1 cones (each dissolve and merge removes one).
  const int removed_cells = rep.num_cone_cells_dissolved;
  if (options.require_uv_area_match &&
      std::abs(rep.num_quads + removed_cells - rep.uv_area) > 1e-6 * (1.0 + std::abs(rep.uv_area)))
    errors.push_back(std::to_string(rep.num_quads) + " quads but the uv area is " + std::to_string(rep.uv_area) +
                     (removed_cells > 0 ? " (" + std::to_string(removed_cells) + " cells removed at valence-1 cones)"
                                        : std::string()));
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) {
    const auto& gv = s.gv[g];
    if (gv.type != GridVertexType::on_vertex || igm.vertex_index_quarters[gv.simplex] == 0) continue;
    if (out_id[g] < 0) continue;  // a dissolved valence-1 cone
    if (check.valence[out_id[g]] != gv.expected_valence) {
      ++rep.cone_valence_mismatches;
      errors.push_back("cone at mesh vertex " + std::to_string(gv.simplex) + " has quad valence " +
                       std::to_string(check.valence[out_id[g]]) + ", expected " + std::to_string(gv.expected_valence));
    }
  }
  if (!errors.empty()) fail(errors, accepted);
  if (owners) {
    owners->clear();
    for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) {
      if (out_id[g] < 0) continue;
      const auto& o = s.gv[takes_place_of[g] >= 0 ? takes_place_of[g] : g];
      owners->push_back({o.type == GridVertexType::on_face ? 0 : o.type == GridVertexType::on_edge ? 1 : 2, o.simplex});
    }
  }
  if (!quiet) {
    std::string text = rep.summary();
    text.pop_back();
    core::log_info(text);
  }
  return result;
}

ExtractResult extract_connectivity(const quantize::IntegerGridMap& igm, const ExtractOptions& options) {
  if (!options.allow_folds || !options.repair_folds || igm.mesh.num_faces() == 0)
    return extract_impl(igm, options, false, nullptr);
  const core::HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
  SanitizeOptions so;
  so.transition_tolerance = options.transition_tolerance;
  so.snap_tolerance = options.snap_tolerance;
  const SanitizedMap map = sanitize_map(igm, topo, so);
  if (map.num_negative == 0) return extract_impl(igm, options, false, nullptr);
  std::string first;
  try {
    return extract_impl(igm, options, true, nullptr);
  } catch (const Error& e) {
    if (e.code() != ErrorCode::stage_failed) throw;
    first = e.what();
  }
  // Fold-tolerant extraction failed (e.g. a fold covers grid points): merge the duplicated grid
  // points by re-triangulating the fold regions (section 7 level 3), then extract again.
  FoldRepair fr;
  std::string why;
  if (!repair_fold_regions(igm, topo, map, options.fold_repair_rings, fr, &why)) {
    core::log_warn("extract: fold-tolerant extraction failed (" + first + "); fold repair not possible: " + why);
    return extract_impl(igm, options, false, nullptr);  // the failure, with report and partial output
  }
  core::log_info("extract: fold-tolerant extraction failed (" + first + "); " + fr.summary);
  std::vector<std::pair<int, int>> owners;
  ExtractResult r = extract_impl(fr.igm, options, false, &owners);
  r.report.num_fold_regions_repaired = static_cast<int>(fr.region_old_faces.size());
  r.report.fold_repair_sectors = fr.sectors;
  for (const auto& faces : fr.region_old_faces) r.report.num_fold_faces_replaced += static_cast<int>(faces.size());
  // Grid points inside a re-triangulated region: back onto the region's original triangles.
  const core::HalfedgeMesh topo2(fr.igm.mesh.triangles, fr.igm.mesh.num_vertices());
  const auto& X = igm.mesh.vertices;
  const auto& T = igm.mesh.triangles;
  for (int g = 0; g < r.mesh.num_vertices(); ++g) {
    int region = -1;
    const auto [type, id] = owners[g];
    if (type == 0 && id >= fr.first_new_face) region = fr.new_face_region[id];
    if (type == 1) {
      const int h0 = topo2.edge_h0(id), h1 = topo2.edge_h1(id);
      const int f0 = core::HalfedgeMesh::face(h0), f1 = h1 >= 0 ? core::HalfedgeMesh::face(h1) : -1;
      if (f0 >= fr.first_new_face && f1 >= fr.first_new_face) region = fr.new_face_region[f0];
    }
    if (r.mesh.vertex_source[g] >= 0) r.mesh.vertex_source[g] = fr.new_to_old_vertex[r.mesh.vertex_source[g]];
    if (region < 0) continue;
    const Eigen::Vector3d p = r.mesh.vertices.row(g).transpose();
    Eigen::Vector3d best = p;
    double best_d = std::numeric_limits<double>::infinity();
    for (int f : fr.region_old_faces[region]) {
      const Eigen::Vector3d c = closest_point_on_triangle(p, X.row(T(f, 0)).transpose(), X.row(T(f, 1)).transpose(),
                                                          X.row(T(f, 2)).transpose());
      if ((c - p).squaredNorm() < best_d) {
        best_d = (c - p).squaredNorm();
        best = c;
      }
    }
    r.mesh.vertices.row(g) = best.transpose();
  }
  return r;
}

}  // namespace

ExtractResult extract_quad_mesh(const quantize::IntegerGridMap& igm, const ExtractOptions& options) {
  ExtractResult r = extract_connectivity(igm, options);
  ExtractReport& rep = r.report;
  if (options.fix_inverted_quads) {
    // Cones and boundary corners (index != 0) stay where the map puts them.
    std::vector<int> fixed;
    for (int v = 0; v < igm.mesh.num_vertices(); ++v)
      if (igm.vertex_index_quarters[v] != 0) fixed.push_back(v);
    UntangleOptions uo;
    uo.target = options.fix_inverted_target;
    const UntangleReport u = untangle_inverted_quads(r.mesh, igm.mesh, igm.edge_feature, fixed, uo);
    rep.num_inverted_quads = u.inverted_before;
    rep.num_inverted_quads_after_fix = u.inverted_after;
    rep.min_scaled_jacobian = u.min_scaled_jacobian_before;
    rep.min_scaled_jacobian_after_fix = u.min_scaled_jacobian_after;
    rep.fix_vertices_moved = u.vertices_moved;
    rep.fix_max_displacement = u.max_displacement;
    rep.min_scaled_jacobian_before_relax = u.min_scaled_jacobian_after;
    if (u.inverted_before > 0)
      core::log_info("extract: inverted quads (scaled Jacobian < 0) " + std::to_string(u.inverted_before) + " -> " +
                     std::to_string(u.inverted_after) + ", min scaled Jacobian " +
                     std::to_string(u.min_scaled_jacobian_before) + " -> " + std::to_string(u.min_scaled_jacobian_after) +
                     " (" + std::to_string(u.vertices_moved) + " vertices moved on the surface, at most " +
                     std::to_string(u.max_displacement) + ")");
    if (options.relax_collapsed_quads) {
      RelaxOptions ro;
      ro.threshold = options.relax_collapsed_threshold;
      // Cones off the feature curves may move (relax_collapsed.h); boundary / feature cones stay.
      const core::HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
      std::vector<char> on_feature(igm.mesh.num_vertices(), 0);
      for (int e = 0; e < topo.num_edges(); ++e)
        if (topo.is_boundary_edge(e) || (!igm.edge_feature.empty() && igm.edge_feature[e] != 0))
          on_feature[topo.from(topo.edge_h0(e))] = on_feature[topo.to(topo.edge_h0(e))] = 1;
      std::vector<int> fixed_relax;
      for (int v : fixed)
        if (on_feature[v]) fixed_relax.push_back(v);
      const RelaxReport x = relax_collapsed_quads(r.mesh, igm.mesh, igm.edge_feature, fixed_relax, ro);
      rep.relax_seed_quads = x.seed_quads;
      rep.relax_rings = x.rings;
      rep.relax_vertices_moved = x.vertices_moved;
      rep.relax_max_displacement = x.max_displacement;
      rep.num_inverted_quads_after_fix = x.inverted_after;
      rep.min_scaled_jacobian_after_fix = x.min_scaled_jacobian_after;
      if (x.seed_quads > 0)
        core::log_info("extract: collapsed quads (scaled Jacobian < " + std::to_string(ro.threshold) + ") " +
                       std::to_string(x.seed_quads) + ": relaxed " + std::to_string(x.rings) + " ring(s), min scaled Jacobian " +
                       std::to_string(x.min_scaled_jacobian_before) + " -> " + std::to_string(x.min_scaled_jacobian_after) +
                       ", inverted " + std::to_string(x.inverted_before) + " -> " + std::to_string(x.inverted_after) + " (" +
                       std::to_string(x.vertices_moved) + " vertices moved, at most " +
                       std::to_string(x.max_displacement) + ")");
    }
  } else {
    for (const auto& q : r.mesh.quads) {
      const double sj = quad_scaled_jacobian(r.mesh.vertices.row(q[0]).transpose(), r.mesh.vertices.row(q[1]).transpose(),
                                             r.mesh.vertices.row(q[2]).transpose(), r.mesh.vertices.row(q[3]).transpose());
      rep.min_scaled_jacobian = std::min(rep.min_scaled_jacobian, sj);
      rep.num_inverted_quads += sj < 0;
    }
    rep.num_inverted_quads_after_fix = rep.num_inverted_quads;
    rep.min_scaled_jacobian_after_fix = rep.min_scaled_jacobian;
  }
  return r;
}

}  // namespace rsp::extract

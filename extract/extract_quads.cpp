// Driver of stage `extract`: sanitize, grid vertices, tracing, faces by the left-turn rule, manifold
// assembly and final validation (design/QUANTIZE_EXTRACT.md 2.10, 6.5, 6.7, 8.1).
#include "extract/extract_quads.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "extract/extraction_state.h"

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
std::vector<Walk> walk_faces(ExtractionState& s) {
  std::vector<Walk> walks;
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
        if (w.vertices.size() > 256) {
          w.problem = "does not close after 256 edges";
          break;
        }
      }
      walks.push_back(std::move(w));
    }
  return walks;
}

}  // namespace

std::string ExtractReport::summary(bool with_rejected_faces) const {
  std::ostringstream os;
  os << "extract: uv triangles +" << num_faces_positive << " -" << num_faces_negative << " 0:" << num_faces_degenerate
     << ", max transition residual " << max_transition_residual << ", max sanitize shift " << max_corner_shift
     << ", snapped " << num_snapped << "\n";
  os << "extract: grid vertices face/edge/vertex " << grid_vertices_on_face << "/" << grid_vertices_on_edge << "/"
     << grid_vertices_on_vertex << ", local edges " << num_local_edges << ", trace steps " << num_trace_steps
     << ", traces through folds " << num_traces_through_folds << "\n";
  os << "extract: quads " << num_quads << " (uv area " << uv_area << "), walks " << num_walks << ", rejected faces "
     << num_faces_rejected << ", boundary loops in/out " << boundary_loops_input << "/" << num_output_boundary_loops
     << ", holes " << num_holes << ", chi in/out " << euler_input << "/" << euler_output << ", cones " << num_cones << ", cone valence mismatches "
     << cone_valence_mismatches << "\n";
  if (with_rejected_faces)
    for (const auto& r : rejected_faces) os << "extract: rejected face " << r << "\n";
  for (const auto& e : errors) os << "extract: error: " << e << "\n";
  return os.str();
}

ExtractResult extract_quad_mesh(const quantize::IntegerGridMap& igm, const ExtractOptions& options) {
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

  // Orientation census (6.5 step 1): degenerate uv triangles always fail; folds only in strict mode.
  std::vector<std::string> errors;
  if (s.map.num_degenerate > 0)
    errors.push_back(std::to_string(s.map.num_degenerate) + " uv triangles are degenerate (first: face " +
                     std::to_string(s.map.first_degenerate) + ")");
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
  std::set<std::pair<int, int>> directed;
  std::map<std::pair<int, int>, int> undirected;
  auto reject = [&](const Walk& w, const std::string& why) {
    ++rep.num_faces_rejected;
    const std::string line = "grid vertices " + ids(w.vertices) + ": " + why;
    if (rep.rejected_faces.size() < 50) rep.rejected_faces.push_back(line);
    core::log_warn("extract: rejected face " + line);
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
      reject(w, "repeats a vertex");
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
  if (rep.num_faces_rejected > 0)
    errors.push_back(std::to_string(rep.num_faces_rejected) + " faces rejected (first: " +
                     rep.rejected_faces.front() + ")");

  QuadMesh& qm = result.mesh;
  qm.vertices.resize(static_cast<int>(s.gv.size()), 3);
  qm.vertex_source.assign(s.gv.size(), -1);
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) {
    qm.vertices.row(g) = s.gv[g].position.transpose();
    if (s.gv[g].type == GridVertexType::on_vertex) qm.vertex_source[g] = s.gv[g].simplex;
  }
  for (const auto& f : accepted) qm.quads.push_back({f[0], f[1], f[2], f[3]});
  std::set<std::pair<int, int>> feature;
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g)
    for (const auto& le : s.gv[g].edges)
      if (le.signal == TraceSignal::ok && le.feature) feature.insert({std::min(g, le.target), std::max(g, le.target)});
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
  if (options.require_uv_area_match && std::abs(rep.num_quads - rep.uv_area) > 1e-6 * (1.0 + std::abs(rep.uv_area)))
    errors.push_back(std::to_string(rep.num_quads) + " quads but the uv area is " + std::to_string(rep.uv_area));
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g) {
    const auto& gv = s.gv[g];
    if (gv.type != GridVertexType::on_vertex || igm.vertex_index_quarters[gv.simplex] == 0) continue;
    if (check.valence[g] != gv.expected_valence) {
      ++rep.cone_valence_mismatches;
      errors.push_back("cone at mesh vertex " + std::to_string(gv.simplex) + " has quad valence " +
                       std::to_string(check.valence[g]) + ", expected " + std::to_string(gv.expected_valence));
    }
  }
  if (!errors.empty()) fail(errors, accepted);
  std::string text = rep.summary();
  text.pop_back();
  core::log_info(text);
  return result;
}

}  // namespace rsp::extract

#include "stages/frame_field/frame_field_stage.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "core/sparse_solver.h"
#include "stages/frame_field/cross_field.h"
#include "stages/frame_field/curvature_field.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/frame_field/trivial_connection.h"
#include "stages/frame_field/wedge_turns.h"

namespace rsp::stages {

const char* frame_field_mode_name(FrameFieldMode mode) {
  switch (mode) {
    case FrameFieldMode::smooth: return "smooth";
    case FrameFieldMode::curvature: return "curvature";
    case FrameFieldMode::prescribed_cones: return "prescribed_cones";
  }
  return "unknown";
}

FrameField compute_frame_field(const FeatureMesh& fm, const FrameFieldOptions& options,
                               FrameFieldReport* report) {
  using core::Error;
  using core::ErrorCode;
  const auto t0 = std::chrono::steady_clock::now();
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  if (!fm.edge_constrained.empty() && static_cast<int>(fm.edge_constrained.size()) != topo.num_edges()) {
    std::ostringstream os;
    os << "frame_field: feature mesh has " << fm.edge_constrained.size() << " edge flags for "
       << topo.num_edges() << " edges";
    throw Error(ErrorCode::bad_input_data, os.str());
  }
  const std::vector<char> none;
  const std::vector<char>& constrained = options.align_to_features ? fm.edge_constrained : none;
  if (options.mode != FrameFieldMode::prescribed_cones && !options.cones.empty())
    throw Error(ErrorCode::bad_config, std::string("frame_field.cones is only used by mode 'prescribed_cones' (mode is '") +
                                           frame_field_mode_name(options.mode) + "')");

  FrameFieldReport rep;
  CrossFieldReport crep;
  std::vector<double> xi;
  PrincipalCurvatures curvatures;
  CurvatureFieldOptions cfo;
  cfo.diffusion_time = options.curvature_diffusion_time;
  cfo.gaussian_epsilon = options.curvature_gaussian_epsilon;
  cfo.aspect_epsilon = options.curvature_aspect_epsilon;
  cfo.max_aspect_ratio = options.max_curvature_aspect;
  switch (options.mode) {
    case FrameFieldMode::smooth: {
      CrossFieldOptions co;
      co.max_power_iterations = options.max_power_iterations;
      co.power_tolerance = options.power_tolerance;
      co.smoothing_steps = options.smoothing_steps;
      co.smoothing_time = options.smoothing_time;
      co.wedge_turn_angle_deg = options.wedge_turn_angle_deg;
      xi = smoothest_cross_field(topo, geom, constrained, co, &crep);
      if (options.round_sector_turns && !constrained.empty()) {
        // Second solve with the sectors whose matched q is clearly off their rounded 3D angle.
        const std::vector<FeatureSector> sectors = feature_sectors(topo, geom.corner_angle, constrained);
        rep.num_sectors = static_cast<int>(sectors.size());
        const FrameField probe = build_reference_frame(topo, geom, xi, constrained, options.seed_face);
        co.prescribed.assign(topo.num_faces(), std::numeric_limits<double>::quiet_NaN());
        std::vector<int> wanted(sectors.size(), -1);
        for (size_t k = 0; k < sectors.size(); ++k) {
          const FeatureSector& s = sectors[k];
          const int q = sector_quarter_turns(topo, probe, s);
          const int qt = std::max(1, static_cast<int>(std::lround(s.angle / (0.5 * M_PI))));
          auto dev = [&](int n) { return std::abs(s.angle - n * 0.5 * M_PI); };
          if (q == qt || (q >= 1 && dev(q) - dev(qt) <= 10.0 * M_PI / 180.0)) continue;
          wanted[k] = qt;
          if (prescribe_sector_turn(geom, s, qt, co.prescribed) > 0) ++rep.num_rounded_sectors;
        }
        if (rep.num_rounded_sectors > 0) {
          xi = smoothest_cross_field(topo, geom, constrained, co, &crep);
          const FrameField check = build_reference_frame(topo, geom, xi, constrained, options.seed_face);
          for (size_t k = 0; k < sectors.size(); ++k)
            if (wanted[k] >= 0 && sector_quarter_turns(topo, check, sectors[k]) != wanted[k]) ++rep.num_unrounded_sectors;
        } else {
          for (int w : wanted) rep.num_unrounded_sectors += w >= 0;
        }
      }
      break;
    }
    case FrameFieldMode::curvature: {
      curvatures = principal_curvatures(fm.mesh, topo, geom, cfo.aspect_epsilon);
      CurvatureFieldReport kr;
      xi = curvature_cross_field(topo, geom, curvatures, constrained, cfo, &kr);
      if (options.smoothing_steps > 0) xi = smooth_cross_field(topo, geom, constrained, xi, options.smoothing_steps,
                                                               options.smoothing_time, options.wedge_turn_angle_deg);
      int conflicting = 0;
      face_alignment_angles(topo, geom, constrained, &conflicting, options.wedge_turn_angle_deg, &crep);
      crep.num_fixed_faces = kr.num_fixed_faces;
      crep.num_conflicting_faces = conflicting;
      crep.energy = cross_field_energy(topo, geom, xi);
      crep.solver_backend = core::SparseSolver(core::SolverKind::spd).backend_name();
      rep.mean_anisotropy = kr.mean_anisotropy;
      break;
    }
    case FrameFieldMode::prescribed_cones: {
      int num_constrained = 0;
      for (char c : constrained) num_constrained += c != 0;
      if (num_constrained > 0) {
        std::ostringstream os;
        os << "frame_field.mode 'prescribed_cones' cannot align the field to the " << num_constrained
           << " constrained (feature / boundary) edges; set frame_field.align_to_features = false";
        throw Error(ErrorCode::bad_config, os.str());
      }
      TrivialConnectionReport tr;
      xi = trivial_connection_field(topo, geom, options.cones, options.seed_face, &tr);
      crep.energy = cross_field_energy(topo, geom, xi);
      crep.solver_backend = core::SparseSolver(core::SolverKind::spd).backend_name();
      rep.max_connection_adjustment = tr.max_adjustment;
      rep.num_generator_rows = tr.num_generator_rows;
      break;
    }
  }
  FrameField ff = build_reference_frame(topo, geom, xi, constrained, options.seed_face, options.canonical_odd_cone_cuts);
  if (options.mode == FrameFieldMode::curvature) {
    ff.vertex_curvature_aspect = curvature_aspect_targets(topo, geom, curvatures, ff, cfo);
    for (double v : ff.vertex_curvature_aspect)
      rep.max_abs_curvature_aspect = std::max(rep.max_abs_curvature_aspect, std::abs(v));
  }
  if (options.mode == FrameFieldMode::prescribed_cones) {
    // The matched field must show exactly the prescribed cones (fails when |x_e| >= pi/4 near a cone).
    std::vector<double> wanted(topo.num_vertices(), 0.0);
    for (const auto& c : options.cones) wanted[c[0]] = c[1] / 4.0;
    int mismatches = 0, first = -1;
    for (int v = 0; v < topo.num_vertices(); ++v)
      if (!topo.is_boundary_vertex(v) && ff.vertex_index[v] != wanted[v]) {
        if (first < 0) first = v;
        ++mismatches;
      }
    if (mismatches > 0) {
      std::ostringstream os;
      os << "frame_field: prescribed cones not reproduced at " << mismatches << " vertices (first: vertex " << first
         << " has index " << ff.vertex_index[first] << ", wanted " << wanted[first]
         << "); the connection needs rotations up to " << rep.max_connection_adjustment
         << " rad per edge (> pi/4): refine the mesh around high-index cones";
      throw Error(ErrorCode::stage_failed, os.str());
    }
  }

  rep.mode = frame_field_mode_name(options.mode);
  rep.num_fixed_faces = crep.num_fixed_faces;
  rep.num_conflicting_faces = crep.num_conflicting_faces;
  rep.num_narrow_sectors = crep.num_narrow_sectors;
  rep.num_turned_sectors = crep.num_turned_sectors;
  rep.num_wedge_faces = crep.num_wedge_faces;
  rep.power_iterations = crep.power_iterations;
  rep.energy = crep.energy;
  rep.solver_backend = crep.solver_backend;
  rep.max_alignment_error = max_alignment_error(topo, geom, constrained, ff.face_angle);
  for (int k : ff.edge_jump) rep.num_jumps += k != 0;
  rep.num_cones = static_cast<int>(ff.cones.size());
  rep.num_boundary_cones = static_cast<int>(ff.boundary_cones.size());
  for (char c : ff.vertex_odd_cone) rep.num_odd_cones += c;
  for (double i : ff.vertex_index) rep.index_sum += i;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rep.num_conflicting_faces > 0)
    core::log_warn("frame_field: " + std::to_string(rep.num_conflicting_faces) +
                   " faces have two or more constrained edges (run features with refine = true)");
  if (rep.num_turned_sectors < rep.num_narrow_sectors) {
    std::ostringstream w;
    w << "frame_field: " << rep.num_narrow_sectors - rep.num_turned_sectors << " of " << rep.num_narrow_sectors
      << " sectors narrower than " << options.wedge_turn_angle_deg
      << " deg between constrained edges have fewer than 3 faces and cannot turn (first at vertex "
      << crep.first_untreated_wedge_vertex << "): they collapse in uv (run features with refine = true)";
    core::log_warn(w.str());
  }
  std::ostringstream os;
  os << "frame_field: " << rep.mode << ", " << rep.num_fixed_faces << " fixed faces, "
     << rep.num_cones << " cones (" << rep.num_odd_cones << " odd), " << rep.num_turned_sectors << " of "
     << rep.num_narrow_sectors << " narrow sectors turned (" << rep.num_wedge_faces << " faces), "
     << rep.num_rounded_sectors << " of " << rep.num_sectors << " sectors re-rounded (" << rep.num_unrounded_sectors
     << " not), " << rep.num_jumps
     << " jump edges, index sum " << rep.index_sum << ", energy " << rep.energy << ", "
     << rep.power_iterations << " power its, " << rep.solver_backend;
  if (options.mode == FrameFieldMode::curvature)
    os << ", mean anisotropy " << rep.mean_anisotropy << ", max |v0| " << rep.max_abs_curvature_aspect;
  if (options.mode == FrameFieldMode::prescribed_cones)
    os << ", max connection change " << rep.max_connection_adjustment << " rad, " << rep.num_generator_rows
       << " generator cycles";
  os << " (" << rep.seconds << " s)";
  core::log_info(os.str());
  if (report) *report = rep;
  return ff;
}

void write_frame_field_obj(const std::string& path, const core::Mesh& mesh, const FrameField& ff,
                           double scale) {
  const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(mesh, topo);
  double mean_edge = 0.0;
  for (double l : geom.halfedge_length) mean_edge += l;
  mean_edge /= std::max<size_t>(1, geom.halfedge_length.size());
  const double half = 0.5 * scale * mean_edge;
  std::ofstream out(path);
  if (!out) throw core::Error(core::ErrorCode::io, "cannot write '" + path + "'");
  out << std::setprecision(12);
  out << "# rsp-remesh frame field: " << topo.num_faces() << " faces, " << ff.cones.size() << " cones\n";
  for (int v = 0; v < mesh.num_vertices(); ++v)
    out << "v " << mesh.vertices(v, 0) << ' ' << mesh.vertices(v, 1) << ' ' << mesh.vertices(v, 2) << '\n';
  const int nv = mesh.num_vertices();
  for (int f = 0; f < topo.num_faces(); ++f) {
    const core::Vec3 c = (mesh.vertices.row(mesh.triangles(f, 0)) + mesh.vertices.row(mesh.triangles(f, 1)) +
                          mesh.vertices.row(mesh.triangles(f, 2))).transpose() / 3.0;
    for (int k = 0; k < 2; ++k) {
      const core::Vec3 d = geom.vector_in_face(f, ff.face_angle[f] + k * M_PI / 2) * half;
      for (const core::Vec3& p : {core::Vec3(c - d), core::Vec3(c + d)})
        out << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    }
  }
  out << "g cross\n";
  for (int f = 0; f < topo.num_faces(); ++f)
    for (int k = 0; k < 2; ++k) {
      const int a = nv + 4 * f + 2 * k + 1;
      out << "l " << a << ' ' << a + 1 << '\n';
    }
  std::map<int, std::vector<int>> by_index;
  for (int v : ff.cones) by_index[static_cast<int>(std::lround(4.0 * ff.vertex_index[v]))].push_back(v);
  for (const auto& group : by_index) {
    out << "g cone_" << group.first << '\n';
    for (int v : group.second) out << "p " << v + 1 << '\n';
  }
  if (!out) throw core::Error(core::ErrorCode::io, "error while writing '" + path + "'");
}

}  // namespace rsp::stages

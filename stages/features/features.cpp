#include "stages/features/features.h"
#include "stages/features/feature_remesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/log.h"
#include "stages/features/feature_cusps.h"
#include "stages/features/feature_flips.h"
#include "stages/features/feature_refine.h"
#include "stages/features/feature_strips.h"

namespace rsp::stages {
namespace {

using Pair = std::pair<int, int>;
Pair undirected(int a, int b) { return a < b ? Pair(a, b) : Pair(b, a); }

core::Vec3 face_normal(const core::Mesh& m, int f) {
  const core::Vec3 a = m.vertices.row(m.triangles(f, 0)).transpose();
  const core::Vec3 b = m.vertices.row(m.triangles(f, 1)).transpose();
  const core::Vec3 c = m.vertices.row(m.triangles(f, 2)).transpose();
  const core::Vec3 n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0 ? core::Vec3(n / len) : core::Vec3::Zero();
}

// Flags of a mesh's edges (ids of its HalfedgeMesh) from a sorted list of constrained pairs.
std::vector<char> flags_from_pairs(const core::HalfedgeMesh& topo, const std::vector<Pair>& pairs) {
  std::vector<char> flags(topo.num_edges(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h = topo.edge_h0(e);
    flags[e] = std::binary_search(pairs.begin(), pairs.end(), undirected(topo.from(h), topo.to(h)));
  }
  return flags;
}

// Noise filter of FeaturesOptions (issue 8): drops whole networks of sharp edges that are short
// or sit in noisy surroundings. sharp: #E, modified in place.
void filter_sharp_networks(const core::Mesh& mesh, const core::HalfedgeMesh& topo, const std::vector<double>& dihedral,
                           const FeaturesOptions& options, std::vector<char>& sharp, FeaturesReport& rep) {
  const int ne = topo.num_edges(), nv = topo.num_vertices();
  std::vector<int> parent(nv);
  for (int v = 0; v < nv; ++v) parent[v] = v;
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> on_network(nv, 0);
  for (int e = 0; e < ne; ++e) {
    if (!sharp[e]) continue;
    const int h = topo.edge_h0(e);
    const int a = find(topo.from(h)), b = find(topo.to(h));
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
    on_network[topo.from(h)] = on_network[topo.to(h)] = 1;
  }
  // Network ids in order of their smallest vertex (deterministic).
  std::vector<int> id(nv, -1);
  int networks = 0;
  for (int v = 0; v < nv; ++v)
    if (on_network[v] && id[find(v)] < 0) id[find(v)] = networks++;
  rep.num_sharp_networks = networks;
  if (networks == 0) return;
  const double diag = (mesh.vertices.colwise().maxCoeff() - mesh.vertices.colwise().minCoeff()).norm();
  std::vector<double> length(networks, 0.0);
  std::vector<int> edges(networks, 0), band(networks, 0), noisy(networks, 0);
  for (int e = 0; e < ne; ++e) {
    const int h = topo.edge_h0(e);
    const int a = topo.from(h), b = topo.to(h);
    if (sharp[e]) {
      const int n = id[find(a)];
      length[n] += (mesh.vertices.row(a) - mesh.vertices.row(b)).norm();
      ++edges[n];
      continue;
    }
    if (topo.is_boundary_edge(e)) continue;
    const int na = on_network[a] ? id[find(a)] : -1, nb = on_network[b] ? id[find(b)] : -1;
    const bool is_noisy = dihedral[e] > options.noise_angle_fraction * options.sharp_angle_deg * M_PI / 180.0;
    for (int n : {na, nb == na ? -1 : nb}) {
      if (n < 0) continue;
      ++band[n];
      noisy[n] += is_noisy;
    }
  }
  std::vector<char> drop(networks, 0);
  for (int n = 0; n < networks; ++n) {
    const double noise = band[n] > 0 ? static_cast<double>(noisy[n]) / band[n] : 0.0;
    if (length[n] < options.min_feature_length * diag) {
      drop[n] = 1;
      ++rep.num_networks_dropped_short;
    } else if (noise > options.max_feature_noise) {
      drop[n] = 1;
      ++rep.num_networks_dropped_noisy;
    } else {
      ++rep.num_networks_kept;
    }
  }
  for (int e = 0; e < ne; ++e) {
    if (!sharp[e]) continue;
    if (drop[id[find(topo.from(topo.edge_h0(e)))]]) {
      sharp[e] = 0;
      ++rep.num_sharp_edges_dropped;
    } else {
      ++rep.num_sharp_edges_kept;
    }
  }
}

}  // namespace

namespace {

// Third auto trigger (FeaturesOptions::remesh_trigger_split_fraction): the refinement of the input splits
// more than `fraction` free edges per constrained edge away from feature corners (parallel curves one
// triangle apart), and at least min_corner_edges such edges end at a corner (the strips reach corners).
// Splits at corners are not counted in the fraction: short noisy curves (spot without the noise filter: 37
// of 42) and the coarsest cube (all 6) have theirs there. 0 disables.
bool split_trigger_fires(int midpoint_splits, int constrained_edges, int corner_edges, double fraction,
                         int min_corner_edges) {
  return fraction > 0.0 && constrained_edges > 0 && midpoint_splits - corner_edges > fraction * constrained_edges &&
         corner_edges >= min_corner_edges;
}

// Free interior edges whose two end points lie on constrained edges and one of which is a feature corner
// (the refinement splits them at their midpoints: a one-triangle strip that reaches a corner).
int corner_strip_edges(const core::HalfedgeMesh& topo, const std::vector<char>& constrained,
                       const std::vector<int>& corners) {
  std::vector<char> on_curve(topo.num_vertices(), 0), corner(topo.num_vertices(), 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (constrained[e]) on_curve[topo.from(topo.edge_h0(e))] = on_curve[topo.to(topo.edge_h0(e))] = 1;
  for (int v : corners) corner[v] = 1;
  int count = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (constrained[e] || topo.is_boundary_edge(e)) continue;
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    count += on_curve[a] && on_curve[b] && (corner[a] || corner[b]);
  }
  return count;
}

// Its remesh target: remesh_faces, but at least ratio x the input's triangles (never coarser than the input).
int split_trigger_remesh_faces(int remesh_faces, int input_faces, double ratio) {
  return std::max(remesh_faces, static_cast<int>(std::ceil(ratio * input_faces)));
}

// What fired the auto remesh (the input mesh's measures; zero for the triggers that do not use them).
struct RemeshTrigger {
  explicit RemeshTrigger(std::string trigger, const StripStats& strip_stats = {})
      : name(std::move(trigger)), strips(strip_stats) {}
  std::string name;              // FeaturesReport::remesh_trigger
  StripStats strips;             // narrow_strips
  int midpoint_splits = 0;       // midpoint_splits: the refinement's count on the input
  int constrained_edges = 0;     // ... and the constrained edges it refers to
  int corner_edges = 0;          // ... and the free edges between curve vertices that end at a corner
};

// features.remesh: a first pass (cap flips, dihedral test, noise filter; no cusp trimming, curve dropping
// or refinement) gives the constraints, the remesher resamples the surface around them, and the second
// pass runs cusp trimming, curve dropping and the refinement on the remeshed mesh with exactly those
// constraints (feature_remesh.h). Detection counts in the report are the first pass's (input mesh).
FeatureMesh detect_features_remeshed(const core::Mesh& input, const FeaturesOptions& options, double slivers,
                                     const RemeshTrigger& why, FeaturesReport* report) {
  const std::string& trigger = why.name;
  const StripStats& strips = why.strips;
  const auto t0 = std::chrono::steady_clock::now();
  FeaturesOptions first = options;
  first.remesh = FeaturesRemesh::off;
  first.refine = false;
  first.cusp_angle_deg = 0.0;
  first.min_curve_length = 0.0;
  first.log_summary = false;
  FeaturesReport first_rep;
  const FeatureMesh detected = detect_features(input, first, &first_rep);
  std::vector<std::array<int, 2>> constrained;
  {
    const core::HalfedgeMesh topo(detected.mesh.triangles, detected.mesh.num_vertices());
    for (int e = 0; e < topo.num_edges(); ++e)
      if (detected.edge_constrained[e] && !topo.is_boundary_edge(e)) {
        const int h = topo.edge_h0(e);
        constrained.push_back({std::min(topo.from(h), topo.to(h)), std::max(topo.from(h), topo.to(h))});
      }
  }
  const auto t1 = std::chrono::steady_clock::now();
  RemeshResult remeshed = remesh_keeping_constraints(detected.mesh, constrained, detected.feature_corners,
                                                     options.remesh_faces, options.remesh_iterations,
                                                     options.remesh_putback_max_turn_deg);
  const double remesh_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  FeaturesOptions second = options;
  second.remesh = FeaturesRemesh::off;
  second.use_given_sharp_edges = true;
  second.given_sharp_edges = std::move(remeshed.constrained_edges);
  second.flip_obtuse_angle_deg = 180.0;
  // The remesher widens narrow sectors' first rings (FeaturesOptions::remesh_cusp_angle_deg).
  if (trigger == "slivers" && options.cusp_angle_deg > 0.0)
    second.cusp_angle_deg = std::max(options.cusp_angle_deg, options.remesh_cusp_angle_deg);
  second.log_summary = false;
  FeaturesReport rep;
  FeatureMesh fm = detect_features(remeshed.mesh, second, &rep);
  fm.num_input_vertices = 0;  // no vertex keeps its input id and position
  rep.num_cap_flips = first_rep.num_cap_flips;
  rep.num_sharp_edges = first_rep.num_sharp_edges;
  rep.num_sharp_networks = first_rep.num_sharp_networks;
  rep.num_networks_kept = first_rep.num_networks_kept;
  rep.num_networks_dropped_short = first_rep.num_networks_dropped_short;
  rep.num_networks_dropped_noisy = first_rep.num_networks_dropped_noisy;
  rep.num_sharp_edges_kept = first_rep.num_sharp_edges_kept;
  rep.num_sharp_edges_dropped = first_rep.num_sharp_edges_dropped;
  rep.num_boundary_edges = first_rep.num_boundary_edges;
  rep.num_input_vertices = input.num_vertices();
  rep.num_input_faces = input.num_faces();
  rep.remeshed = true;
  rep.remesh_trigger = trigger;
  rep.strip_longest_run = strips.longest_run;
  rep.strip_converging_rungs = strips.converging_rungs;
  rep.trigger_midpoint_splits = why.midpoint_splits;
  rep.trigger_constrained_edges = why.constrained_edges;
  rep.trigger_corner_strip_edges = why.corner_edges;
  rep.sliver_fraction = slivers;
  rep.num_remesh_faces = remeshed.mesh.num_faces();
  rep.remesh_max_distance = remeshed.max_distance;
  rep.remesh_vertices_off_curves = remeshed.vertices_off_curves;
  rep.remesh_vertices_on_coarse_curves = remeshed.vertices_on_coarse_curves;
  rep.remesh_seconds = remesh_seconds;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream os;
  os << "features: remeshed (";
  if (trigger == "narrow_strips")
    os << "a run of " << strips.longest_run << " narrow strip edges between curves meeting at >= "
       << options.remesh_trigger_strip_angle_deg << " deg";
  else if (trigger == "midpoint_splits")
    os << "the refinement would split " << why.midpoint_splits << " free edges between curve vertices, "
       << why.corner_edges << " of them at feature corners; the others are more than " << options.remesh_trigger_split_fraction
       << " of the " << why.constrained_edges << " constrained edges; target " << options.remesh_faces << " faces";
  else if (trigger == "on")
    os << "features.remesh = on";
  else
    os << 100.0 * slivers << "% of the faces have a corner below " << options.remesh_trigger_angle_deg << " deg";
  os << "): " << input.num_faces() << " -> " << rep.num_remesh_faces
     << " faces, max distance " << rep.remesh_max_distance << " of the diagonal, "
     << rep.remesh_vertices_off_curves << " curve vertices not put back on the input curves (+ "
     << rep.remesh_vertices_on_coarse_curves << " on coarse input curves), " << remesh_seconds << " s; "
     << first_rep.num_sharp_edges << " sharp edges in " << first_rep.num_sharp_networks << " networks: kept "
     << first_rep.num_networks_kept << " (" << first_rep.num_sharp_edges_kept << " edges), dropped "
     << first_rep.num_networks_dropped_short << " short + " << first_rep.num_networks_dropped_noisy << " noisy; "
     << rep.num_cusp_edges_dropped << " cusp edges unflagged, " << rep.num_curves << " curves (" << rep.num_dropped_curves
     << " dropped), " << rep.num_feature_corners << " corners, " << rep.num_barycentre_splits << " barycentre + "
     << rep.num_midpoint_splits << " midpoint + " << rep.num_wedge_splits << " wedge splits, " << rep.num_output_faces
     << " faces (" << rep.seconds << " s)";
  if (options.log_summary) core::log_info(os.str());
  if (report) *report = rep;
  return fm;
}

}  // namespace

FeatureMesh detect_features(const core::Mesh& input, const FeaturesOptions& options,
                            FeaturesReport* report) {
  using core::Error;
  using core::ErrorCode;
  const auto t0 = std::chrono::steady_clock::now();
  if (!(options.sharp_angle_deg >= 0.0))
    throw Error(ErrorCode::bad_config, "features.sharp_angle_deg must be >= 0");
  if (!(options.min_curve_length >= 0.0))
    throw Error(ErrorCode::bad_config, "features.min_curve_length must be >= 0");
  if (!(options.min_feature_length >= 0.0))
    throw Error(ErrorCode::bad_config, "features.min_feature_length must be >= 0");
  if (!(options.max_feature_noise >= 0.0 && options.max_feature_noise <= 1.0))
    throw Error(ErrorCode::bad_config, "features.max_feature_noise must be in [0, 1]");
  if (!(options.noise_angle_fraction >= 0.0 && options.noise_angle_fraction <= 1.0))
    throw Error(ErrorCode::bad_config, "features.noise_angle_fraction must be in [0, 1]");
  if (!(options.cusp_angle_deg >= 0.0 && options.cusp_angle_deg < 90.0))
    throw Error(ErrorCode::bad_config, "features.cusp_angle_deg must be in [0, 90)");
  if (!(options.remesh_cusp_angle_deg >= 0.0 && options.remesh_cusp_angle_deg < 90.0))
    throw Error(ErrorCode::bad_config, "features.remesh_cusp_angle_deg must be in [0, 90)");
  if (!(options.cusp_trim_width >= 0.0))
    throw Error(ErrorCode::bad_config, "features.cusp_trim_width must be >= 0");
  if (!(options.corner_turn_angle_deg >= 0.0))
    throw Error(ErrorCode::bad_config, "features.corner_turn_angle_deg must be >= 0");
  if (!(options.flip_max_dihedral_deg >= 0.0))
    throw Error(ErrorCode::bad_config, "features.flip_max_dihedral_deg must be >= 0");
  if (!(options.refine_barycentre_min_apex_deg >= 0.0 && options.refine_barycentre_min_apex_deg <= 180.0))
    throw Error(ErrorCode::bad_config, "features.refine_barycentre_min_apex_deg must be in [0, 180]");
  if (!(options.refine_flip_max_dihedral_deg >= 0.0))
    throw Error(ErrorCode::bad_config, "features.refine_flip_max_dihedral_deg must be >= 0");
  if (!(options.remesh_faces >= 1)) throw Error(ErrorCode::bad_config, "features.remesh_faces must be >= 1");
  if (!(options.remesh_iterations >= 1)) throw Error(ErrorCode::bad_config, "features.remesh_iterations must be >= 1");
  if (!(options.remesh_putback_max_turn_deg >= 0.0 && options.remesh_putback_max_turn_deg <= 180.0))
    throw Error(ErrorCode::bad_config, "features.remesh_putback_max_turn_deg must be in [0, 180]");
  if (!(options.remesh_trigger_angle_deg >= 0.0 && options.remesh_trigger_angle_deg <= 60.0))
    throw Error(ErrorCode::bad_config, "features.remesh_trigger_angle_deg must be in [0, 60]");
  if (!(options.remesh_trigger_fraction >= 0.0 && options.remesh_trigger_fraction <= 1.0))
    throw Error(ErrorCode::bad_config, "features.remesh_trigger_fraction must be in [0, 1]");
  if (!(options.remesh_trigger_strip_rungs >= 0))
    throw Error(ErrorCode::bad_config, "features.remesh_trigger_strip_rungs must be >= 0");
  if (!(options.remesh_trigger_strip_angle_deg >= 0.0 && options.remesh_trigger_strip_angle_deg <= 90.0))
    throw Error(ErrorCode::bad_config, "features.remesh_trigger_strip_angle_deg must be in [0, 90]");
  if (!(options.remesh_trigger_strip_gap > 0.0))
    throw Error(ErrorCode::bad_config, "features.remesh_trigger_strip_gap must be > 0");
  if (!(options.remesh_trigger_split_fraction >= 0.0))
    throw Error(ErrorCode::bad_config, "features.remesh_trigger_split_fraction must be >= 0");
  if (!(options.remesh_trigger_split_corners >= 0))
    throw Error(ErrorCode::bad_config, "features.remesh_trigger_split_corners must be >= 0");
  if (!(options.remesh_split_min_face_ratio >= 0.0 && options.remesh_split_min_face_ratio <= 100.0))
    throw Error(ErrorCode::bad_config, "features.remesh_split_min_face_ratio must be in [0, 100]");
  double slivers = 0.0;
  // The narrow-strip trigger (auto only) is tested below, once the constraints are final.
  bool strip_trigger = false;
  if (options.remesh != FeaturesRemesh::off && !options.use_given_sharp_edges) {
    const bool has_user = !options.user_feature_edges.empty() || !options.feature_edges_file.empty();
    if (options.remesh == FeaturesRemesh::on && has_user)
      throw Error(ErrorCode::bad_config, "features.remesh = on cannot be combined with user feature edges (their "
                                         "vertex ids refer to the input mesh); set features.remesh to off or auto");
    slivers = sliver_fraction(input, options.remesh_trigger_angle_deg);
    if (options.remesh == FeaturesRemesh::on)
      return detect_features_remeshed(input, options, slivers, RemeshTrigger{"on"}, report);
    if (!has_user && slivers > options.remesh_trigger_fraction)
      return detect_features_remeshed(input, options, slivers, RemeshTrigger{"slivers"}, report);
    strip_trigger = !has_user;
  }
  FeaturesReport rep;
  rep.num_input_vertices = input.num_vertices();
  rep.num_input_faces = input.num_faces();
  rep.sliver_fraction = slivers;

  // User edges (vertex pairs of the input) are read first: they are protected from the cap flips.
  std::vector<std::array<int, 2>> user = options.user_feature_edges;
  if (!options.feature_edges_file.empty()) {
    const auto from_file = read_feature_edge_file(options.feature_edges_file);
    user.insert(user.end(), from_file.begin(), from_file.end());
  }
  // Cap triangles are flipped away before anything else (feature_flips.h); vertices are kept.
  core::Mesh flipped;
  if (options.flip_obtuse_angle_deg < 180.0) {
    std::vector<Pair> keep;
    for (const auto& uv : user) keep.push_back(undirected(uv[0], uv[1]));
    std::sort(keep.begin(), keep.end());
    flipped = input;
    rep.num_cap_flips = flip_cap_edges(flipped, keep, options.flip_obtuse_angle_deg, options.flip_max_dihedral_deg);
  }
  const core::Mesh& mesh = rep.num_cap_flips > 0 ? flipped : input;

  const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const int ne = topo.num_edges();
  std::vector<Pair> edge_pairs(ne);
  for (int e = 0; e < ne; ++e) {
    const int h = topo.edge_h0(e);
    edge_pairs[e] = undirected(topo.from(h), topo.to(h));
  }

  // Constrained edges: boundary, sharp by dihedral angle, user-given.
  FeatureMesh fm;
  fm.mesh = mesh;
  fm.edge_constrained.assign(ne, 0);
  std::vector<char> sharp(ne, 0);
  std::vector<Pair> given;  // FeaturesOptions::given_sharp_edges, sorted
  for (const auto& ab : options.given_sharp_edges) given.push_back(undirected(ab[0], ab[1]));
  std::sort(given.begin(), given.end());
  std::vector<double> dihedral(ne, 0.0);
  const double sharp_limit = options.sharp_angle_deg * M_PI / 180.0;
  for (int e = 0; e < ne; ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    if (h1 < 0) {
      fm.edge_constrained[e] = 1;
      ++rep.num_boundary_edges;
      continue;
    }
    const core::Vec3 n0 = face_normal(mesh, h0 / 3), n1 = face_normal(mesh, h1 / 3);
    dihedral[e] = std::atan2(n0.cross(n1).norm(), n0.dot(n1));
    if (options.use_given_sharp_edges ? std::binary_search(given.begin(), given.end(), edge_pairs[e])
                                      : dihedral[e] > sharp_limit) {
      sharp[e] = 1;
      ++rep.num_sharp_edges;
    }
  }
  if (options.use_given_sharp_edges)
    rep.num_sharp_edges_kept = rep.num_sharp_edges;
  else
    filter_sharp_networks(mesh, topo, dihedral, options, sharp, rep);
  for (int e = 0; e < ne; ++e) fm.edge_constrained[e] |= sharp[e];
  if (!user.empty()) {
    std::vector<std::pair<Pair, int>> sorted(ne);
    for (int e = 0; e < ne; ++e) sorted[e] = {edge_pairs[e], e};
    std::sort(sorted.begin(), sorted.end());
    std::vector<char> is_user(ne, 0);
    for (const auto& uv : user) {
      const Pair p = undirected(uv[0], uv[1]);
      auto it = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(p, -1));
      if (it == sorted.end() || it->first != p) {
        std::ostringstream os;
        os << "user feature edge (" << uv[0] << ", " << uv[1] << ") is not an edge of the mesh";
        throw Error(ErrorCode::bad_input_data, os.str());
      }
      is_user[it->second] = 1;
    }
    for (int e = 0; e < ne; ++e) {
      rep.num_user_edges += is_user[e];
      fm.edge_constrained[e] |= is_user[e];
    }
  }
  {
    std::vector<char> protect(ne, 0);
    for (int e = 0; e < ne; ++e) protect[e] = fm.edge_constrained[e] && !sharp[e];  // boundary and user edges
    rep.num_cusp_edges_dropped = drop_cusp_edges(mesh, fm.edge_constrained, protect, options.cusp_angle_deg,
                                                 options.cusp_drop_branch, options.cusp_trim_width,
                                                 options.cusp_trim_junctions);
    for (int e = 0; e < ne; ++e)
      if (sharp[e] && !fm.edge_constrained[e]) sharp[e] = 0;
  }
  compute_feature_curves(fm, options.corner_turn_angle_deg);

  // Drop short non-boundary curves (lengths relative to the bounding-box diagonal).
  if (options.min_curve_length > 0.0 && mesh.num_vertices() > 0) {
    const double diag = (mesh.vertices.colwise().maxCoeff() - mesh.vertices.colwise().minCoeff()).norm();
    std::vector<double> length(fm.num_curves, 0.0);
    std::vector<char> has_boundary(fm.num_curves, 0), has_user(fm.num_curves, 0);
    for (int e = 0; e < ne; ++e) {
      const int c = fm.edge_curve[e];
      if (c < 0) continue;
      length[c] += (mesh.vertices.row(edge_pairs[e].first) - mesh.vertices.row(edge_pairs[e].second)).norm();
      has_boundary[c] |= topo.is_boundary_edge(e);
      has_user[c] |= (fm.edge_constrained[e] && !sharp[e] && !topo.is_boundary_edge(e));
    }
    std::vector<char> drop(fm.num_curves, 0);
    for (int c = 0; c < fm.num_curves; ++c) {
      drop[c] = !has_boundary[c] && !has_user[c] && length[c] < options.min_curve_length * diag;
      rep.num_dropped_curves += drop[c];
    }
    for (int e = 0; e < ne; ++e)
      if (fm.edge_curve[e] >= 0 && drop[fm.edge_curve[e]]) {
        fm.edge_constrained[e] = 0;
        ++rep.num_dropped_edges;
      }
    if (rep.num_dropped_edges > 0) compute_feature_curves(fm, options.corner_turn_angle_deg);
  }

  StripStats strips;
  if (strip_trigger) {
    // Second auto trigger (feature_strips.h): on the constraints the refinement would get.
    strips = narrow_strip_stats(mesh, topo, fm.edge_constrained, options.remesh_trigger_strip_angle_deg,
                                options.remesh_trigger_strip_gap);
    rep.strip_longest_run = strips.longest_run;
    rep.strip_converging_rungs = strips.converging_rungs;
    if (options.remesh_trigger_strip_rungs > 0 && strips.longest_run >= options.remesh_trigger_strip_rungs)
      return detect_features_remeshed(input, options, slivers, RemeshTrigger{"narrow_strips", strips}, report);
  }

  std::vector<Pair> constrained;
  for (int e = 0; e < ne; ++e)
    if (fm.edge_constrained[e]) constrained.push_back(edge_pairs[e]);
  std::sort(constrained.begin(), constrained.end());

  if (options.refine) {
    RefineOptions ro;
    ro.barycentre_min_apex_deg = options.refine_barycentre_min_apex_deg;
    ro.flip_slivers = options.refine_flip_slivers;
    ro.flip_max_dihedral_deg = options.refine_flip_max_dihedral_deg;
    ro.flip_below_angle_deg = options.refine_flip_below_angle_deg;
    RefineResult refined = refine_for_constraints(mesh, constrained, ro);
    if (strip_trigger) {
      // Third auto trigger: parallel curves one triangle apart (remesh_trigger_split_fraction). The remesh
      // keeps at least the input's density (remesh_split_min_face_ratio).
      rep.trigger_midpoint_splits = refined.midpoint_splits;
      rep.trigger_constrained_edges = static_cast<int>(constrained.size());
      rep.trigger_corner_strip_edges = corner_strip_edges(topo, fm.edge_constrained, fm.feature_corners);
      if (split_trigger_fires(refined.midpoint_splits, rep.trigger_constrained_edges, rep.trigger_corner_strip_edges,
                              options.remesh_trigger_split_fraction, options.remesh_trigger_split_corners)) {
        FeaturesOptions denser = options;
        denser.remesh_faces = split_trigger_remesh_faces(options.remesh_faces, input.num_faces(),
                                                         options.remesh_split_min_face_ratio);
        RemeshTrigger why{"midpoint_splits"};
        why.strips = strips;
        why.midpoint_splits = refined.midpoint_splits;
        why.constrained_edges = rep.trigger_constrained_edges;
        why.corner_edges = rep.trigger_corner_strip_edges;
        return detect_features_remeshed(input, denser, slivers, why, report);
      }
    }
    rep.num_barycentre_splits = refined.barycentre_splits;
    rep.num_midpoint_splits = refined.midpoint_splits;
    rep.num_wedge_splits = refined.wedge_splits;
    rep.num_sliver_flips = refined.sliver_flips;
    if (refined.barycentre_splits + refined.midpoint_splits + refined.wedge_splits + refined.sliver_flips > 0) {
      fm.mesh = std::move(refined.mesh);
      const core::HalfedgeMesh rtopo(fm.mesh.triangles, fm.mesh.num_vertices());
      fm.edge_constrained = flags_from_pairs(rtopo, constrained);
      compute_feature_curves(fm, options.corner_turn_angle_deg);
    }
  }
  {
    const core::HalfedgeMesh ftopo(fm.mesh.triangles, fm.mesh.num_vertices());
    fm.edge_boundary.assign(ftopo.num_edges(), 0);
    for (int e = 0; e < ftopo.num_edges(); ++e) fm.edge_boundary[e] = ftopo.is_boundary_edge(e);
  }
  fm.num_input_vertices = mesh.num_vertices();

  rep.num_constrained_edges = static_cast<int>(std::count(fm.edge_constrained.begin(), fm.edge_constrained.end(), 1));
  rep.num_curves = fm.num_curves;
  rep.num_feature_corners = static_cast<int>(fm.feature_corners.size());
  rep.num_output_vertices = fm.mesh.num_vertices();
  rep.num_output_faces = fm.mesh.num_faces();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream os;
  os << "features: " << rep.num_cap_flips << " cap flips, " << rep.num_sharp_edges << " sharp edges in " << rep.num_sharp_networks
     << " networks: kept " << rep.num_networks_kept << " (" << rep.num_sharp_edges_kept << " edges), dropped "
     << rep.num_networks_dropped_short << " short + " << rep.num_networks_dropped_noisy << " noisy ("
     << rep.num_sharp_edges_dropped << " edges), " << rep.num_cusp_edges_dropped << " cusp edges unflagged; " << rep.num_sharp_edges_kept << " sharp + " << rep.num_boundary_edges << " boundary + "
     << rep.num_user_edges << " user edges, " << rep.num_curves << " curves ("
     << rep.num_dropped_curves << " dropped), " << rep.num_feature_corners << " corners, "
     << rep.num_barycentre_splits << " barycentre + " << rep.num_midpoint_splits
     << " midpoint + " << rep.num_wedge_splits << " wedge splits, " << rep.num_sliver_flips << " sliver flips, " << rep.num_output_faces << " faces (" << rep.seconds << " s)";
  if (strip_trigger && options.refine)
    os << "; not remeshed: longest narrow strip run " << rep.strip_longest_run << ", " << rep.trigger_midpoint_splits
       << " midpoint splits for " << rep.trigger_constrained_edges << " constrained edges (" << rep.trigger_corner_strip_edges
       << " at corners)";
  if (options.log_summary) core::log_info(os.str());
  if (report) *report = rep;
  return fm;
}

}  // namespace rsp::stages

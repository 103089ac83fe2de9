#include "benchmarks/batch/speed.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "benchmarks/batch/runner.h"
#include "core/error.h"
#include "core/mesh_io.h"
#include "core/subdivision.h"

namespace rsp::pipeline::bench {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {
using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

core::Mesh decimate(const core::Mesh& m, int triangles) {
  OMesh om;
  std::vector<OMesh::VertexHandle> vh(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v)
    vh[v] = om.add_vertex(OMesh::Point(m.vertices(v, 0), m.vertices(v, 1), m.vertices(v, 2)));
  for (int f = 0; f < m.num_faces(); ++f) om.add_face(vh[m.triangles(f, 0)], vh[m.triangles(f, 1)], vh[m.triangles(f, 2)]);
  OpenMesh::Decimater::DecimaterT<OMesh> dec(om);
  OpenMesh::Decimater::ModQuadricT<OMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OMesh>::Handle flips;
  OpenMesh::Decimater::ModAspectRatioT<OMesh>::Handle aspect;
  dec.add(quadric);
  dec.add(flips);
  dec.add(aspect);
  dec.module(quadric).unset_max_err();
  dec.module(aspect).set_aspect_ratio(10.0);
  dec.module(aspect).set_binary(true);
  dec.initialize();
  dec.decimate_to_faces(0, static_cast<size_t>(triangles));
  om.garbage_collection();
  core::Mesh out;
  out.vertices.resize(static_cast<Eigen::Index>(om.n_vertices()), 3);
  for (auto v : om.vertices()) {
    const auto p = om.point(v);
    out.vertices.row(v.idx()) << p[0], p[1], p[2];
  }
  out.triangles.resize(static_cast<Eigen::Index>(om.n_faces()), 3);
  for (auto f : om.faces()) {
    int k = 0;
    for (auto v : om.fv_range(f)) out.triangles(f.idx(), k++) = v.idx();
  }
  return out;
}
}  // namespace

core::Mesh resample_mesh(const core::Mesh& base, int triangles) {
  core::Mesh m = base;
  while (m.num_faces() < 2 * triangles) m = core::subdivide(m, core::SubdivisionScheme::loop);
  core::Mesh d = decimate(m, triangles);
  if (d.num_faces() > static_cast<int>(1.01 * triangles))
    throw Error(ErrorCode::bad_input_data, "resample: the decimater stopped at " + std::to_string(d.num_faces()) +
                                               " triangles for " + std::to_string(triangles));
  return d;
}

double growth_exponent(const std::vector<double>& n, const std::vector<double>& t) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (size_t i = 0; i < n.size() && i < t.size(); ++i) {
    if (!(n[i] > 0) || !(t[i] > 0)) continue;
    const double x = std::log(n[i]), y = std::log(t[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
    ++k;
  }
  const double den = k * sxx - sx * sx;
  if (k < 2 || std::abs(den) < 1e-300) return std::numeric_limits<double>::quiet_NaN();
  return (k * sxy - sx * sy) / den;
}

std::vector<SpeedPoint> run_speed_benchmark(const SpeedOptions& o) {
  const core::Mesh base = core::read_mesh(o.base_mesh);
  fs::create_directories(o.output_dir);
  std::vector<SpeedPoint> points;
  for (int n : o.sizes) {
    SpeedPoint pt;
    pt.requested = n;
    const std::string name = "n" + std::to_string(n);
    const fs::path dir = fs::path(o.output_dir) / name;
    fs::create_directories(dir);
    const std::string mesh_path = (dir / "input.obj").string();
    std::fprintf(stderr, "rsp-bench speed: resampling %s to %d triangles ...\n", o.base_mesh.c_str(), n);
    const core::Mesh m = resample_mesh(base, n);
    core::write_obj(mesh_path, m);
    pt.triangles = m.num_faces();
    BenchConfig c;
    c.rsp_remesh = o.rsp_remesh;
    c.output_dir = o.output_dir;
    c.cache = false;
    c.set = o.set;
    ManifestEntry e{name, mesh_path, o.target_faces};
    const std::string out = (dir / "out.obj").string(), log = (dir / "log.txt").string();
    for (const char* f : {"out.obj", "out.report.json", "out.metrics.json"}) fs::remove(dir / f);
    std::fprintf(stderr, "rsp-bench speed: %d triangles through rsp-remesh ...\n", pt.triangles);
    const ProcessResult p = run_process(rsp_command(c, e, o.target_faces, out), o.time_limit_seconds, log);
    pt.row = rsp_row(name, o.target_faces, p, o.time_limit_seconds, out, log);
    std::fprintf(stderr, "rsp-bench speed: %d triangles: %s, %.1f s wall, %.1f s cpu, %.0f MB\n", pt.triangles,
                 pt.row.status.c_str(), p.wall_seconds, p.cpu_seconds, p.peak_rss_mb);
    points.push_back(pt);
  }
  return points;
}

std::string speed_markdown(const std::vector<SpeedPoint>& pts, const SpeedOptions& o) {
  std::vector<std::string> stages;
  for (const auto& p : pts)
    for (const auto& [s, t] : p.row.stage_seconds)
      if (std::find(stages.begin(), stages.end(), s) == stages.end()) stages.push_back(s);
  std::ostringstream out;
  char buf[64];
  auto f = [&](double v, const char* fmt = "%.2f") {
    if (std::isnan(v)) return std::string();
    std::snprintf(buf, sizeof buf, fmt, v);
    return std::string(buf);
  };
  out << "| triangles | status |";
  for (const auto& s : stages) out << " " << s << " s |";
  out << " stages sum s | wall s | cpu s | peak MB | quads |\n|---|---|";
  for (size_t i = 0; i < stages.size() + 5; ++i) out << "---|";
  out << "\n";
  std::vector<double> ns;
  std::vector<std::vector<double>> ts(stages.size() + 3);
  for (const auto& p : pts) {
    out << "| " << p.triangles << " | " << p.row.status << (p.row.stage.empty() ? "" : " in " + p.row.stage) << " |";
    double sum = 0;
    ns.push_back(p.triangles);
    for (size_t i = 0; i < stages.size(); ++i) {
      double t = std::numeric_limits<double>::quiet_NaN();
      for (const auto& [s, v] : p.row.stage_seconds)
        if (s == stages[i]) t = v;
      if (!std::isnan(t)) sum += t;
      ts[i].push_back(p.row.ok() ? t : std::numeric_limits<double>::quiet_NaN());
      out << " " << f(t) << " |";
    }
    const bool ok = p.row.ok();
    ts[stages.size()].push_back(ok ? sum : std::numeric_limits<double>::quiet_NaN());
    ts[stages.size() + 1].push_back(ok ? p.row.cpu_seconds : std::numeric_limits<double>::quiet_NaN());
    ts[stages.size() + 2].push_back(ok ? p.row.peak_rss_mb : std::numeric_limits<double>::quiet_NaN());
    out << " " << f(sum) << " | " << f(p.row.wall_seconds) << " | " << f(p.row.cpu_seconds) << " | "
        << f(p.row.peak_rss_mb, "%.0f") << " | " << (ok ? std::to_string(p.row.faces()) : "") << " |\n";
  }
  out << "| growth exponent (ok rows) | |";
  for (size_t i = 0; i < stages.size(); ++i) out << " " << f(growth_exponent(ns, ts[i])) << " |";
  out << " " << f(growth_exponent(ns, ts[stages.size()])) << " | | " << f(growth_exponent(ns, ts[stages.size() + 1]))
      << " | " << f(growth_exponent(ns, ts[stages.size() + 2])) << " | |\n";
  out << "\nBase mesh " << o.base_mesh << ", target " << o.target_faces
      << " quads, no cache; stage times are wall seconds from report.json, cpu and peak memory (ru_maxrss) "
         "from wait4. Growth exponent: least-squares slope of log t on log n.\n";
  return out.str();
}

Json speed_json(const std::vector<SpeedPoint>& pts) {
  Json a = Json::array();
  for (const auto& p : pts) {
    Json r = p.row.to_json();
    r["requested_triangles"] = p.requested;
    r["triangles"] = p.triangles;
    a.push_back(r);
  }
  return {{"points", a}};
}

}  // namespace rsp::pipeline::bench

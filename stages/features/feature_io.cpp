// Feature-edge file reader and OBJ-with-l-lines writer (stages/features/features.h).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/error.h"
#include "core/halfedge.h"
#include "stages/features/features.h"

namespace rsp::stages {

std::vector<std::array<int, 2>> read_feature_edge_file(const std::string& path) {
  using core::Error;
  using core::ErrorCode;
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::missing_input, "cannot open feature edge file '" + path + "'");
  std::vector<std::array<int, 2>> edges;
  std::string line;
  int line_no = 0, vertices_seen = 0;
  auto bad = [&](const std::string& why) {
    std::ostringstream os;
    os << path << ":" << line_no << ": " << why << ": '" << line << "'";
    throw Error(ErrorCode::bad_input_data, os.str());
  };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string body = line.substr(0, line.find('#'));
    std::istringstream ls(body);
    std::string first;
    if (!(ls >> first)) continue;
    if (first == "v") {
      ++vertices_seen;
      continue;
    }
    if (first == "l") {
      std::vector<int> ids;
      std::string tok;
      while (ls >> tok) {
        const std::string idx = tok.substr(0, tok.find('/'));
        int i = 0;
        try {
          size_t used = 0;
          i = std::stoi(idx, &used);
          if (used != idx.size()) bad("bad vertex index");
        } catch (const std::logic_error&) {
          bad("bad vertex index");
        }
        if (i == 0) bad("OBJ index 0");
        ids.push_back(i > 0 ? i - 1 : vertices_seen + i);
      }
      if (ids.size() < 2) bad("l record with fewer than two vertices");
      for (size_t k = 0; k + 1 < ids.size(); ++k) {
        if (ids[k] < 0 || ids[k + 1] < 0) bad("negative vertex index");
        edges.push_back({ids[k], ids[k + 1]});
      }
      continue;
    }
    if (!first.empty() && (std::isdigit(static_cast<unsigned char>(first[0])) || first[0] == '-')) {
      std::istringstream ps(body);
      long long a = 0, b = 0;
      std::string rest;
      if (!(ps >> a >> b) || (ps >> rest)) bad("expected two vertex ids");
      if (a < 0 || b < 0) bad("negative vertex id");
      edges.push_back({static_cast<int>(a), static_cast<int>(b)});
      continue;
    }
    // Other OBJ records (f, vt, vn, g, o, ...) are ignored.
  }
  return edges;
}

void write_feature_obj(const std::string& path, const FeatureMesh& fm) {
  std::ofstream out(path);
  if (!out) throw core::Error(core::ErrorCode::io, "cannot write '" + path + "'");
  out << std::setprecision(17);
  out << "# rsp-remesh feature mesh: " << fm.mesh.num_vertices() << " vertices, "
      << fm.mesh.num_faces() << " faces, " << fm.num_curves << " curves, "
      << fm.feature_corners.size() << " corners\n";
  for (int v = 0; v < fm.mesh.num_vertices(); ++v)
    out << "v " << fm.mesh.vertices(v, 0) << ' ' << fm.mesh.vertices(v, 1) << ' ' << fm.mesh.vertices(v, 2)
        << '\n';
  for (int f = 0; f < fm.mesh.num_faces(); ++f)
    out << "f " << fm.mesh.triangles(f, 0) + 1 << ' ' << fm.mesh.triangles(f, 1) + 1 << ' '
        << fm.mesh.triangles(f, 2) + 1 << '\n';
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  std::vector<std::pair<int, int>> by_curve;  // (curve, edge)
  for (int e = 0; e < topo.num_edges(); ++e)
    if (fm.edge_constrained[e]) by_curve.push_back({fm.edge_curve[e], e});
  std::sort(by_curve.begin(), by_curve.end());
  int current = -2;
  for (const auto& ce : by_curve) {
    if (ce.first != current) {
      current = ce.first;
      out << "g curve_" << current << '\n';
    }
    const int h = topo.edge_h0(ce.second);
    out << "l " << topo.from(h) + 1 << ' ' << topo.to(h) + 1 << '\n';
  }
  if (!fm.feature_corners.empty()) out << "g feature_corners\n";
  for (int v : fm.feature_corners) out << "p " << v + 1 << '\n';
  if (!out) throw core::Error(core::ErrorCode::io, "error while writing '" + path + "'");
}

}  // namespace rsp::stages

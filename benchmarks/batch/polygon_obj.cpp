#include "benchmarks/batch/polygon_obj.h"

#include <fstream>
#include <sstream>

#include "core/error.h"

namespace rsp::pipeline::bench {
using core::Error;
using core::ErrorCode;

PolygonMesh read_polygon_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::missing_input, "cannot read " + path);
  std::vector<double> xyz;
  PolygonMesh m;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string tag;
    if (!(s >> tag)) continue;
    if (tag == "v") {
      double x, y, z;
      if (!(s >> x >> y >> z))
        throw Error(ErrorCode::bad_input_data, path + ":" + std::to_string(line_no) + ": bad vertex line");
      xyz.insert(xyz.end(), {x, y, z});
    } else if (tag == "f") {
      std::vector<int> face;
      std::string tok;
      const long nv = static_cast<long>(xyz.size() / 3);
      while (s >> tok) {
        long idx = 0;
        try {
          idx = std::stol(tok.substr(0, tok.find('/')));
        } catch (const std::exception&) {
          throw Error(ErrorCode::bad_input_data, path + ":" + std::to_string(line_no) + ": bad face index '" + tok + "'");
        }
        const long i = idx > 0 ? idx - 1 : nv + idx;
        if (idx == 0 || i < 0 || i >= nv)
          throw Error(ErrorCode::bad_input_data, path + ":" + std::to_string(line_no) + ": face index " +
                                                     tok + " out of range (" + std::to_string(nv) + " vertices so far)");
        face.push_back(static_cast<int>(i));
      }
      if (face.size() < 3)
        throw Error(ErrorCode::bad_input_data, path + ":" + std::to_string(line_no) + ": face with fewer than 3 vertices");
      m.faces.push_back(std::move(face));
    }
  }
  m.vertices.resize(static_cast<Eigen::Index>(xyz.size() / 3), 3);
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    for (int k = 0; k < 3; ++k) m.vertices(i, k) = xyz[3 * i + k];
  return m;
}

}  // namespace rsp::pipeline::bench

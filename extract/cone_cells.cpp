// Dissolving folded cells at valence-1 cones (see cone_cells.h; QEx face split at a repeated vertex).
#include "extract/cone_cells.h"

#include <set>

namespace rsp::extract {

int folded_cone_cell_apex(const std::array<int, 4>& w, const std::function<bool(int)>& is_valence1_cone) {
  for (int i = 0; i < 4; ++i) {
    const int c = w[i], y0 = w[(i + 1) % 4], x = w[(i + 2) % 4], y1 = w[(i + 3) % 4];
    if (y0 == y1 && c != x && c != y0 && x != y0 && is_valence1_cone(c)) return i;
  }
  return -1;
}

ConeCellRepair dissolve_folded_cone_cells(const std::vector<std::vector<int>>& faces,
                                          const std::vector<std::array<int, 4>>& folded,
                                          const std::function<bool(int)>& is_valence1_cone,
                                          const std::function<bool(int)>& movable) {
  ConeCellRepair rep;
  std::set<int> used, glued;
  for (const auto& f : faces) used.insert(f.begin(), f.end());
  for (const auto& w : folded) {
    const int i = folded_cone_cell_apex(w, is_valence1_cone);
    auto cell = [&] {
      return "[" + std::to_string(w[0]) + " " + std::to_string(w[1]) + " " + std::to_string(w[2]) + " " +
             std::to_string(w[3]) + "]";
    };
    if (i < 0) {
      rep.problems.push_back("cell " + cell() + " is not a folded cone cell");
      continue;
    }
    const int c = w[i], y = w[(i + 1) % 4];
    if (used.count(c)) {
      rep.problems.push_back("cone " + std::to_string(c) + " of folded cell " + cell() + " lies on other faces too");
      continue;
    }
    if (!glued.insert(y).second) {
      rep.problems.push_back("grid vertex " + std::to_string(y) + " is the glued corner of two folded cells");
      continue;
    }
    ++rep.cells_dissolved;
    rep.removed_vertices.push_back(c);
    if (movable(y)) rep.moved_to_cone.push_back({y, c});
  }
  return rep;
}

}  // namespace rsp::extract

// Local repair of a greedy rounding by joint +-1 / +-2 moves of the integer rows near the
// non-positive faces (local_repair.h; Coudert-Osmont et al. 2024 improvement step, 3.5 / 6.3).
#include "quantize/local_repair.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "core/exact_predicates.h"

namespace rsp::quantize {

using Eigen::Vector2d;
using Term = core::VariableReducer::Term;

std::string LocalRepairResult::summary() const {
  std::ostringstream os;
  os << "local repair: " << bad_before << " -> " << bad_after << " non-positive faces, " << moves << " move(s), "
     << candidate_rows << " candidate rows, " << evaluations << " evaluations, " << seconds << " s";
  return os.str();
}

int count_non_positive(const LocalRepairProblem& p, const Eigen::VectorXd& x, double* negative_area) {
  int bad = 0;
  double neg = 0.0;
  const int nf = static_cast<int>(p.face_disk_vertex.size());
  for (int f = 0; f < nf; ++f) {
    const auto& d = p.face_disk_vertex[f];
    const Vector2d p0 = x.segment<2>(2 * d[0]), p1 = x.segment<2>(2 * d[1]), p2 = x.segment<2>(2 * d[2]);
    const int sg = core::orient2d_sign(p0, p1, p2);
    if (sg > 0) continue;
    if (sg == 0 && p.face_collinear_ok[f] && p0 != p1 && p1 != p2 && p2 != p0) continue;
    ++bad;
    const Vector2d e1 = p1 - p0, e2 = p2 - p0;
    neg += std::max(0.0, -(e1.x() * e2.y() - e1.y() * e2.x()));
  }
  if (negative_area) *negative_area = neg;
  return bad;
}

namespace {

struct Score {
  int bad = 0;
  double neg = 0.0;
  bool better_than(const Score& o) const {
    if (bad != o.bad) return bad < o.bad;
    return neg < o.neg - 1e-12 * std::max(1.0, o.neg);
  }
};

struct Move {
  std::vector<std::pair<int, int>> deltas;  // (row, delta)
  Score score;
};

}  // namespace

LocalRepairResult local_repair(const LocalRepairProblem& p, const LocalRepairOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  LocalRepairResult res;
  res.values = p.values;
  const int n = p.num_variables, m = static_cast<int>(p.rows.size());
  // Parametric reducer: rows f_r(x) - z_r = 0 with z_r kept free (highest priority).
  core::VariableReducer red(n + m);
  for (int r = 0; r < m; ++r) red.set_priority(n + r, 1 << 20);
  p.add_map_constraints(red);
  for (int r = 0; r < m; ++r) {
    std::vector<Term> row = p.rows[r];
    row.push_back({n + r, -1.0});
    red.add_equality(row, 0.0, -1);
  }
  core::SparseMatrix t;
  Eigen::VectorXd x0;
  red.build(t, x0);
  const std::vector<int> fv = red.free_variables();
  int ny = 0;
  while (ny < static_cast<int>(fv.size()) && fv[ny] < n) ++ny;
  std::vector<int> z_col(m, -1);  // column of z_r in t (-1: z_r was eliminated, not a parameter)
  for (int c = ny; c < static_cast<int>(fv.size()); ++c) z_col[fv[c] - n] = c;
  // t has n + m rows (x then z): keep the x rows, split the columns into y and z.
  const int nz = static_cast<int>(fv.size()) - ny;
  std::vector<Eigen::Triplet<double>> trip_y, trip_z;
  for (int c = 0; c < t.outerSize(); ++c)
    for (core::SparseMatrix::InnerIterator it(t, c); it; ++it) {
      if (it.row() >= n) continue;
      if (c < ny) trip_y.emplace_back(it.row(), c, it.value());
      else trip_z.emplace_back(it.row(), c - ny, it.value());
    }
  core::SparseMatrix ty(n, ny), tz(n, nz);
  ty.setFromTriplets(trip_y.begin(), trip_y.end());
  tz.setFromTriplets(trip_z.begin(), trip_z.end());
  const Eigen::VectorXd x0n = x0.head(n);
  const core::SparseMatrix tyt = ty.transpose();
  const core::SparseMatrix h = tyt * (*p.a) * ty;
  core::SparseSolver solver(core::SolverKind::spd);
  solver.compute(h);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(nz);
  for (int r = 0; r < m; ++r)
    if (z_col[r] >= 0) z[z_col[r] - ny] = p.values[r];
  const Eigen::VectorXd xp = tz * z + x0n;
  const Eigen::VectorXd rhs0 = tyt * (*p.b - (*p.a) * xp);
  const Eigen::VectorXd y = solver.solve(rhs0);
  Eigen::VectorXd x = ty * y + xp;

  // Integer functionals as affine functions of z: reverse index row -> (functional, coefficient).
  std::vector<std::vector<std::pair<int, double>>> affects(m);
  for (int j = 0; j < static_cast<int>(p.integers.size()); ++j) {
    double c = 0.0;
    for (const auto& [id, coef] : red.reduce(p.integers[j], 0.0, &c))
      if (id >= n) affects[id - n].push_back({j, coef});
  }
  auto integral = [&](const std::vector<std::pair<int, int>>& deltas) {
    std::unordered_map<int, double> acc;
    for (const auto& [r, d] : deltas)
      for (const auto& [j, c] : affects[r]) acc[j] += c * d;
    for (const auto& [j, v] : acc)
      if (std::abs(v - std::round(v)) > opt.integer_tolerance) return false;
    return true;
  };

  // Vertex -> faces for the ring search; disk vertex -> z rows of its expression.
  int nv = 0;
  for (const auto& f : p.face_mesh_vertex) nv = std::max({nv, f[0] + 1, f[1] + 1, f[2] + 1});
  std::vector<std::vector<int>> vfaces(nv);
  for (int f = 0; f < static_cast<int>(p.face_mesh_vertex.size()); ++f)
    for (int c = 0; c < 3; ++c) vfaces[p.face_mesh_vertex[f][c]].push_back(f);

  std::map<int, Eigen::VectorXd> response;  // row -> dx / dz_r (one back-substitution each)
  auto response_of = [&](int r) -> const Eigen::VectorXd& {
    auto it = response.find(r);
    if (it != response.end()) return it->second;
    const Eigen::VectorXd col = tz.col(z_col[r] - ny);
    const Eigen::VectorXd rhs = tyt * ((*p.a) * col);
    Eigen::VectorXd dx = col - ty * solver.solve(rhs);
    return response.emplace(r, std::move(dx)).first->second;
  };
  auto score_of = [&](const Eigen::VectorXd& xx) {
    Score s;
    s.bad = count_non_positive(p, xx, &s.neg);
    ++res.evaluations;
    return s;
  };
  Score cur = score_of(x);
  res.bad_before = cur.bad;
  std::vector<int> delta_total(m, 0);
  Eigen::VectorXd trial(x.size());
  // Tabu search: at a local minimum the best non-tabu move is taken anyway (at most opt.max_uphill
  // times in a row); the best state seen is returned.
  Score best_seen = cur;
  std::vector<int> best_delta = delta_total;
  std::vector<int> tabu_until(m, -1);
  int uphill = 0;
  for (int round = 0; round < opt.max_rounds && cur.bad > 0; ++round) {
    // Candidate rows: z terms of the vertices within opt.rings rings of the bad faces, nearest first.
    std::vector<int> stamp(nv, -1), front, next;
    for (int f = 0; f < static_cast<int>(p.face_disk_vertex.size()); ++f) {
      const auto& d = p.face_disk_vertex[f];
      const Vector2d p0 = x.segment<2>(2 * d[0]), p1 = x.segment<2>(2 * d[1]), p2 = x.segment<2>(2 * d[2]);
      const int sg = core::orient2d_sign(p0, p1, p2);
      if (sg > 0 || (sg == 0 && p.face_collinear_ok[f] && p0 != p1 && p1 != p2 && p2 != p0)) continue;
      for (const int v : p.face_mesh_vertex[f])
        if (stamp[v] < 0) stamp[v] = 0, front.push_back(v);
    }
    std::vector<int> cand;
    std::vector<char> in_cand(m, 0);
    for (int ring = 0; ring <= opt.rings && static_cast<int>(cand.size()) < opt.max_candidates; ++ring) {
      for (const int v : front)
        for (const int f : vfaces[v])
          for (int c = 0; c < 3; ++c) {
            if (p.face_mesh_vertex[f][c] != v) continue;
            for (int k = 0; k < 2; ++k) {
              double cst = 0.0;
              for (const auto& [id, coef] : red.expression(2 * p.face_disk_vertex[f][c] + k, &cst)) {
                const int r = id - n;
                if (r < 0 || in_cand[r] || z_col[r] < 0) continue;
                in_cand[r] = 1;
                cand.push_back(r);
              }
            }
          }
      next.clear();
      for (const int v : front)
        for (const int f : vfaces[v])
          for (const int w : p.face_mesh_vertex[f])
            if (stamp[w] < 0) stamp[w] = ring + 1, next.push_back(w);
      front.swap(next);
    }
    if (static_cast<int>(cand.size()) > opt.max_candidates) cand.resize(opt.max_candidates);
    res.candidate_rows = std::max(res.candidate_rows, static_cast<int>(cand.size()));
    std::vector<Move> singles;
    for (const int r : cand)
      for (const int d : {1, -1, 2, -2}) {
        if (tabu_until[r] >= round) continue;
        Move mv;
        mv.deltas = {{r, d}};
        if (!integral(mv.deltas)) continue;
        trial = x + double(d) * response_of(r);
        mv.score = score_of(trial);
        singles.push_back(mv);
      }
    std::sort(singles.begin(), singles.end(), [](const Move& a, const Move& b) { return a.score.better_than(b.score); });
    Move best;
    best.score = cur;
    if (!singles.empty() && singles.front().score.better_than(best.score)) best = singles.front();
    const bool improving_single = !best.deltas.empty();
    // Pairs of the best single moves (two cones of one cluster, a cone and its feature line, ...).
    const int k = std::min<int>(opt.pair_candidates, static_cast<int>(singles.size()));
    for (int i = 0; i < k; ++i)
      for (int j = i + 1; j < k; ++j) {
        if (singles[i].deltas[0].first == singles[j].deltas[0].first) continue;
        Move mv;
        mv.deltas = {singles[i].deltas[0], singles[j].deltas[0]};
        if (!integral(mv.deltas)) continue;
        trial = x;
        for (const auto& [r, d] : mv.deltas) trial += double(d) * response_of(r);
        mv.score = score_of(trial);
        if (mv.score.better_than(best.score)) best = mv;
      }
    if (best.deltas.empty() && !improving_single) {
      // local minimum: the least bad single move, unless the uphill budget is spent
      if (singles.empty() || uphill >= opt.max_uphill) break;
      best = singles.front();
      ++uphill;
    } else {
      uphill = 0;
    }
    // Accumulated deltas must stay integral together (checked on the total).
    std::vector<std::pair<int, int>> total;
    for (const auto& [r, d] : best.deltas) delta_total[r] += d;
    for (int r = 0; r < m; ++r)
      if (delta_total[r] != 0) total.push_back({r, delta_total[r]});
    if (!integral(total)) {
      for (const auto& [r, d] : best.deltas) delta_total[r] -= d;
      break;
    }
    for (const auto& [r, d] : best.deltas) {
      x += double(d) * response_of(r);
      tabu_until[r] = round + opt.tabu_rounds;
    }
    cur = best.score;
    ++res.moves;
    if (cur.better_than(best_seen)) best_seen = cur, best_delta = delta_total;
  }
  delta_total = best_delta;
  res.moves = 0;
  for (int r = 0; r < m; ++r) res.moves += std::abs(delta_total[r]);
  res.bad_after = best_seen.bad;
  for (int r = 0; r < m; ++r) {
    res.values[r] = p.values[r] + delta_total[r];
    res.changed |= delta_total[r] != 0;
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace rsp::quantize

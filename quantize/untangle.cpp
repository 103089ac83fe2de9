// Garanzha et al. 2021 ("Foldover-free maps in 50 lines of code") in reduced variables
// (QUANTIZE_EXTRACT.md 6.4): per triangle f(J) = ((1-theta) |J|_F^2 + theta (1 + det^2)) / chi(det, eps),
// chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2, minimized by L-BFGS for a decreasing sequence of eps.
#include "quantize/untangle.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>

#include "core/error.h"
#include "core/exact_predicates.h"

namespace rsp::quantize {

using Eigen::Matrix2d;
using Eigen::Vector2d;
using Eigen::VectorXd;
using SpMat = Eigen::SparseMatrix<double>;

namespace {

// chi(D, eps), stable for D << 0 (paper eq. 3).
double chi(double eps, double d) {
  const double r = std::sqrt(eps * eps + d * d);
  return d >= 0 ? 0.5 * (d + r) : 0.5 * eps * eps / (r - d);
}
double chi_deriv(double eps, double d) { return 0.5 + 0.5 * d / std::sqrt(eps * eps + d * d); }

// Points of the sub-problem: x = xb + ts (z - z0) on the affected rows.
struct Sub {
  const UntangleMesh* mesh = nullptr;
  std::vector<int> faces;  // active faces
  SpMat ts;                // #x by #z (selected columns of t)
  double total_area = 0.0;
  double theta = 1.0 / 128.0;
  std::vector<int> anchors;         // points pulled to anchor_pos (winding repair, see untangle())
  VectorXd anchor_pos;              // #x
  double anchor_weight = 0.0;       // per coordinate, energy units per squared length
};

Vector2d point(const VectorXd& x, int p) { return {x[2 * p], x[2 * p + 1]}; }

double face_det(const UntangleMesh& m, int f, const VectorXd& x) {
  const auto& v = m.faces[f];
  Matrix2d p;
  p.col(0) = point(x, v[1]) - point(x, v[0]);
  p.col(1) = point(x, v[2]) - point(x, v[0]);
  return (p * m.ref_inverse[f]).determinant();
}

double min_det(const Sub& s, const VectorXd& x) {
  double md = 1e300;
  for (const int f : s.faces) md = std::min(md, face_det(*s.mesh, f, x));
  return md;
}

// Normalized energy over the active faces; gx (size of x) receives d E / d x if non-null.
double energy(const Sub& s, const VectorXd& x, double eps, VectorXd* gx) {
  const UntangleMesh& m = *s.mesh;
  double e = 0.0;
  if (gx) gx->setZero(x.size());
  for (const int f : s.faces) {
    const auto& v = m.faces[f];
    Matrix2d p;
    p.col(0) = point(x, v[1]) - point(x, v[0]);
    p.col(1) = point(x, v[2]) - point(x, v[0]);
    const Matrix2d& ri = m.ref_inverse[f];
    const Matrix2d j = p * ri;
    const double d = j.determinant();
    const double c = chi(eps, d);
    const double num = (1.0 - s.theta) * j.squaredNorm() + s.theta * (1.0 + d * d);
    const double w = m.ref_area[f] / s.total_area;
    e += w * num / c;
    if (!gx) continue;
    Matrix2d dd;  // d det / d J
    dd << j(1, 1), -j(1, 0), -j(0, 1), j(0, 0);
    const Matrix2d gj = w * (((1.0 - s.theta) * 2.0 * j + s.theta * 2.0 * d * dd) / c - num * chi_deriv(eps, d) / (c * c) * dd);
    const Matrix2d gp = gj * ri.transpose();
    for (int k = 0; k < 2; ++k) {
      (*gx)[2 * v[1] + k] += gp(k, 0);
      (*gx)[2 * v[2] + k] += gp(k, 1);
      (*gx)[2 * v[0] + k] -= gp(k, 0) + gp(k, 1);
    }
  }
  for (const int p : s.anchors)
    for (int k = 0; k < 2; ++k) {
      const double d = x[2 * p + k] - s.anchor_pos[2 * p + k];
      e += s.anchor_weight * d * d;
      if (gx) (*gx)[2 * p + k] += 2.0 * s.anchor_weight * d;
    }
  return e;
}

// Energy of face f (weight w) at coordinates q = (x0, y0, x1, y1, x2, y2); g receives the gradient.
double face_energy(const UntangleMesh& m, int f, const double* q, double eps, double theta, double w, double* g) {
  Matrix2d p;
  p << q[2] - q[0], q[4] - q[0], q[3] - q[1], q[5] - q[1];
  const Matrix2d& ri = m.ref_inverse[f];
  const Matrix2d j = p * ri;
  const double d = j.determinant();
  const double c = chi(eps, d);
  const double num = (1.0 - theta) * j.squaredNorm() + theta * (1.0 + d * d);
  Matrix2d dd;
  dd << j(1, 1), -j(1, 0), -j(0, 1), j(0, 0);
  const Matrix2d gj = w * (((1.0 - theta) * 2.0 * j + theta * 2.0 * d * dd) / c - num * chi_deriv(eps, d) / (c * c) * dd);
  const Matrix2d gp = gj * ri.transpose();
  for (int k = 0; k < 2; ++k) {
    g[2 + k] = gp(k, 0);
    g[4 + k] = gp(k, 1);
    g[k] = -gp(k, 0) - gp(k, 1);
  }
  return w * num / c;
}

// Newton with per-face Hessians (central differences of the analytic gradient) projected to SPD,
// reduced by ts, Armijo backtracking. Much faster than L-BFGS on stiff anisotropic references.
int newton(const Sub& s, const VectorXd& xb, const VectorXd& z0, VectorXd& z, VectorXd& x, double eps,
           double max_step, int max_iterations) {
  const UntangleMesh& m = *s.mesh;
  auto eval = [&](const VectorXd& zz, VectorXd& xx) {
    xx = xb + s.ts * (zz - z0);
    return energy(s, xx, eps, nullptr);
  };
  double fval = eval(z, x);
  const SpMat tst = s.ts.transpose();
  int it = 0;
  std::vector<Eigen::Triplet<double>> trip;
  for (; it < max_iterations; ++it) {
    VectorXd gx = VectorXd::Zero(x.size());
    trip.clear();
    for (const int f : s.faces) {
      const auto& v = m.faces[f];
      double q[6], g0[6], gp[6], gm[6];
      for (int c = 0; c < 3; ++c) q[2 * c] = x[2 * v[c]], q[2 * c + 1] = x[2 * v[c] + 1];
      const double w = m.ref_area[f] / s.total_area;
      face_energy(m, f, q, eps, s.theta, w, g0);
      const double h = 1e-7 * std::sqrt(m.ref_area[f]);
      Eigen::Matrix<double, 6, 6> hm;
      for (int a = 0; a < 6; ++a) {
        const double qa = q[a];
        q[a] = qa + h;
        face_energy(m, f, q, eps, s.theta, w, gp);
        q[a] = qa - h;
        face_energy(m, f, q, eps, s.theta, w, gm);
        q[a] = qa;
        for (int b = 0; b < 6; ++b) hm(b, a) = (gp[b] - gm[b]) / (2 * h);
      }
      hm = 0.5 * (hm + hm.transpose()).eval();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(hm);
      Eigen::Matrix<double, 6, 1> ev = es.eigenvalues().cwiseMax(0.0);
      hm = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
      for (int a = 0; a < 6; ++a) {
        const int ia = 2 * v[a / 2] + a % 2;
        gx[ia] += g0[a];
        for (int b = 0; b < 6; ++b) trip.emplace_back(ia, 2 * v[b / 2] + b % 2, hm(a, b));
      }
    }
    SpMat hx(x.size(), x.size());
    hx.setFromTriplets(trip.begin(), trip.end());
    const VectorXd g = tst * gx;
    if (!(g.lpNorm<Eigen::Infinity>() > 1e-15)) break;
    SpMat hz = tst * hx * s.ts;
    double tr = 0.0;
    for (int i = 0; i < hz.rows(); ++i) tr += hz.coeff(i, i);
    const double reg = 1e-8 * std::max(1e-300, tr / std::max<Eigen::Index>(1, hz.rows()));
    for (int i = 0; i < hz.rows(); ++i) hz.coeffRef(i, i) += reg;
    Eigen::SimplicialLDLT<SpMat> ldlt(hz);
    if (ldlt.info() != Eigen::Success) break;
    VectorXd d = -ldlt.solve(g);
    double gd = g.dot(d);
    if (!(gd < 0)) d = -g, gd = g.dot(d);
    double a = 1.0;
    const double dmax = d.lpNorm<Eigen::Infinity>();
    if (dmax > max_step) a = max_step / dmax;
    bool accepted = false;
    VectorXd xn;
    double fn = 0.0;
    for (int ls = 0; ls < 40; ++ls, a *= 0.5) {
      const VectorXd zn = z + a * d;
      fn = eval(zn, xn);
      if (std::isfinite(fn) && fn <= fval + 1e-4 * a * gd) {
        z = zn;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    const double df = fval - fn;
    fval = fn;
    x = xn;
    if (df <= 1e-12 * std::abs(fval)) break;
  }
  return it + 1;
}

// L-BFGS with Armijo backtracking on z; x is kept equal to xb + ts (z - z0). Returns iterations.
int lbfgs(const Sub& s, const VectorXd& xb, const VectorXd& z0, VectorXd& z, VectorXd& x, double eps,
          double max_step, const UntangleOptions& opt) {
  auto eval = [&](const VectorXd& zz, VectorXd& xx, VectorXd* gz) {
    xx = xb + s.ts * (zz - z0);
    VectorXd gx;
    const double e = energy(s, xx, eps, gz ? &gx : nullptr);
    if (gz) *gz = s.ts.transpose() * gx;
    return e;
  };
  VectorXd g;
  double fval = eval(z, x, &g);
  std::deque<VectorXd> ss, ys;
  std::deque<double> rhos;
  int it = 0;
  VectorXd xn, gn;
  for (; it < opt.max_lbfgs_iterations; ++it) {
    if (!(g.lpNorm<Eigen::Infinity>() > 1e-14)) break;
    VectorXd q = g;
    std::vector<double> alpha(ss.size());
    for (int i = static_cast<int>(ss.size()) - 1; i >= 0; --i) {
      alpha[i] = rhos[i] * ss[i].dot(q);
      q -= alpha[i] * ys[i];
    }
    if (!ss.empty()) q *= ss.back().dot(ys.back()) / ys.back().squaredNorm();
    for (size_t i = 0; i < ss.size(); ++i) q += ss[i] * (alpha[i] - rhos[i] * ys[i].dot(q));
    VectorXd d = -q;
    double gd = g.dot(d);
    if (!(gd < 0)) {
      ss.clear(), ys.clear(), rhos.clear();
      d = -g;
      gd = g.dot(d);
    }
    double a = 1.0;
    const double dmax = d.lpNorm<Eigen::Infinity>();
    if (dmax * a > max_step) a = max_step / dmax;  // cap the displacement of any point coordinate
    double fn = 0.0;
    bool accepted = false;
    for (int ls = 0; ls < 50; ++ls, a *= 0.5) {
      const VectorXd zn = z + a * d;
      fn = eval(zn, xn, &gn);
      if (std::isfinite(fn) && fn <= fval + 1e-4 * a * gd) {
        const VectorXd sk = zn - z, yk = gn - g;
        const double sy = sk.dot(yk);
        if (sy > 1e-16 * sk.norm() * yk.norm()) {
          ss.push_back(sk), ys.push_back(yk), rhos.push_back(1.0 / sy);
          if (static_cast<int>(ss.size()) > opt.lbfgs_history) ss.pop_front(), ys.pop_front(), rhos.pop_front();
        }
        z = zn;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    const double df = fval - fn;
    fval = fn;
    x = xn;
    g = gn;
    if (df <= 1e-13 * std::abs(fval)) break;
  }
  return it;
}

// Tutte-style restart (Floater / Tutte: uniform positive edge weights): y on the columns `cols`
// minimizes sum over the active faces of sum_edges |x_a - x_b|^2 with the other columns fixed.
// Edges lie in one chart each (disk charts), so seams and the reducer's rows stay exact.
void harmonic_restart(const Sub& s, VectorXd& y, const std::vector<int>& cols, const SpMat& t, const VectorXd& x0) {
  const UntangleMesh& m = *s.mesh;
  const int nx = static_cast<int>(t.rows());
  std::vector<Eigen::Triplet<double>> trip;
  for (const int f : s.faces)
    for (int c = 0; c < 3; ++c) {
      const int a = m.faces[f][c], b = m.faces[f][(c + 1) % 3];
      for (int k = 0; k < 2; ++k) {
        trip.emplace_back(2 * a + k, 2 * a + k, 1.0);
        trip.emplace_back(2 * b + k, 2 * b + k, 1.0);
        trip.emplace_back(2 * a + k, 2 * b + k, -1.0);
        trip.emplace_back(2 * b + k, 2 * a + k, -1.0);
      }
    }
  SpMat l(nx, nx);
  l.setFromTriplets(trip.begin(), trip.end());
  VectorXd yfix = y;
  for (const int c : cols) yfix[c] = 0.0;
  const VectorXd xfix = t * yfix + x0;
  SpMat h = SpMat(s.ts.transpose()) * l * s.ts;
  double tr = 0.0;
  for (int i = 0; i < h.rows(); ++i) tr += h.coeff(i, i);
  for (int i = 0; i < h.rows(); ++i) h.coeffRef(i, i) += 1e-10 * tr / std::max<Eigen::Index>(1, h.rows());
  Eigen::SimplicialLDLT<SpMat> ldlt(h);
  if (ldlt.info() != Eigen::Success) return;
  const VectorXd z = ldlt.solve(-(s.ts.transpose() * (l * xfix)));
  if (ldlt.info() != Eigen::Success || !z.allFinite()) return;
  for (size_t i = 0; i < cols.size(); ++i) y[cols[i]] = z[i];
}

struct PassResult {
  int outer = 0, lbfgs = 0, flips = 0;
};

// Garanzha's outer loop (eps schedule) on one sub-problem.
PassResult run_pass(const Sub& s, VectorXd& y, const std::vector<int>& cols, const SpMat& t, const VectorXd& x0,
                    double max_step, const UntangleOptions& opt) {
  PassResult r;
  VectorXd z0(cols.size());
  for (size_t i = 0; i < cols.size(); ++i) z0[i] = y[cols[i]];
  VectorXd z = z0;
  const VectorXd xb = t * y + x0;
  VectorXd x = xb;
  auto exact_flips = [&]() {
    int n = 0;
    for (const int f : s.faces) {
      const auto& v = s.mesh->faces[f];
      n += core::orient2d_sign(point(x, v[0]), point(x, v[1]), point(x, v[2])) <= 0;
    }
    return n;
  };
  double md = min_det(s, x);
  double eps = std::sqrt(1e-14 + 0.04 * std::pow(std::min(md, 0.0), 2));
  r.flips = exact_flips();
  int best_flips = r.flips, stalled = 0;
  double best_md = md;
  for (; r.outer < opt.max_outer_iterations; ++r.outer) {
    const double e_prev = energy(s, x, eps, nullptr);
    r.lbfgs += opt.newton ? newton(s, xb, z0, z, x, eps, max_step, opt.max_newton_iterations)
                          : lbfgs(s, xb, z0, z, x, eps, max_step, opt);
    const double e = energy(s, x, eps, nullptr);
    md = min_det(s, x);
    r.flips = exact_flips();
    const double sigma = std::max(1.0 - e / e_prev, 0.1);
    const double mu = (1.0 - sigma) * chi(eps, md);
    if (md < mu)
      eps = 2.0 * std::sqrt(mu * (mu - md));
    else
      eps = 1e-10;
    if (r.flips == 0 && md > 0 && std::abs(e_prev - e) <= opt.stop_relative_energy * e) {
      ++r.outer;
      break;
    }
    // Stalled (typically an infeasible configuration, e.g. fixed integer points that force a fold):
    // no fewer flips and no larger min det for `max_stalled_iterations` epsilon updates.
    if (r.flips < best_flips || md > best_md + 1e-2 * std::abs(best_md)) {
      best_flips = std::min(best_flips, r.flips);
      best_md = std::max(best_md, md);
      stalled = 0;
    } else if (++stalled >= opt.max_stalled_iterations) {
      ++r.outer;
      break;
    }
  }
  for (size_t i = 0; i < cols.size(); ++i) y[cols[i]] = z[i];
  return r;
}

}  // namespace

UntangleMesh make_untangle_mesh(const std::vector<std::array<int, 3>>& faces, int num_points,
                                const std::vector<std::array<Vector2d, 3>>& reference,
                                const std::vector<std::array<Vector2d, 3>>* fallback) {
  if (reference.size() != faces.size() || (fallback && fallback->size() != faces.size()))
    throw core::Error(core::ErrorCode::internal, "untangle: reference triangles do not match the faces");
  UntangleMesh m;
  m.faces = faces;
  m.num_points = num_points;
  const size_t nf = faces.size();
  m.ref_inverse.resize(nf);
  m.ref_area.assign(nf, 0.0);
  auto edge_matrix = [](const std::array<Vector2d, 3>& t) {
    Matrix2d r;
    r.col(0) = t[1] - t[0];
    r.col(1) = t[2] - t[0];
    return r;
  };
  auto good = [](const Matrix2d& r) {
    const double d = r.determinant();
    return std::isfinite(d) && d > 1e-12 * std::max(1e-300, r.squaredNorm());
  };
  double area_sum = 0.0;
  int n_good = 0;
  std::vector<char> ok(nf, 0);
  for (size_t f = 0; f < nf; ++f) {
    const Matrix2d r = edge_matrix(reference[f]);
    if (!good(r)) continue;
    ok[f] = 1;
    m.ref_inverse[f] = r.inverse();
    m.ref_area[f] = 0.5 * r.determinant();
    area_sum += m.ref_area[f];
    ++n_good;
  }
  const double mean_area = n_good > 0 ? area_sum / n_good : 0.5;
  for (size_t f = 0; f < nf; ++f) {
    if (ok[f]) continue;
    Matrix2d r;
    r << 1.0, 0.0, 0.0, 1.0;  // right isosceles
    if (fallback) {
      const Matrix2d rf = edge_matrix((*fallback)[f]);
      if (good(rf)) r = rf;
    }
    r *= std::sqrt(mean_area / (0.5 * r.determinant()));
    m.ref_inverse[f] = r.inverse();
    m.ref_area[f] = mean_area;
  }
  return m;
}

std::vector<int> non_positive_faces(const UntangleMesh& mesh, const VectorXd& x) {
  std::vector<int> bad;
  for (int f = 0; f < static_cast<int>(mesh.faces.size()); ++f) {
    const auto& v = mesh.faces[f];
    if (core::orient2d_sign(point(x, v[0]), point(x, v[1]), point(x, v[2])) <= 0) bad.push_back(f);
  }
  return bad;
}

namespace {

// Vertices (mesh.corner_vertex groups) none of whose faces is non-positive and whose angle sum is
// more than pi/4 off mesh.vertex_expected_sum; 0 without the guard.
int wrong_angle_sums(const UntangleMesh& m, const VectorXd& x) {
  if (m.corner_vertex.empty()) return 0;
  const int nv = static_cast<int>(m.vertex_expected_sum.size());
  std::vector<double> sum(nv, 0.0);
  std::vector<char> folded(nv, 0), used(nv, 0);
  for (int f = 0; f < static_cast<int>(m.faces.size()); ++f) {
    const auto& v = m.faces[f];
    const bool bad = core::orient2d_sign(point(x, v[0]), point(x, v[1]), point(x, v[2])) <= 0;
    for (int c = 0; c < 3; ++c) {
      const int g = m.corner_vertex[3 * f + c];
      const Vector2d p0 = point(x, v[c]);
      const Vector2d e1 = point(x, v[(c + 1) % 3]) - p0, e2 = point(x, v[(c + 2) % 3]) - p0;
      sum[g] += std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
      folded[g] |= bad;
      used[g] = 1;
    }
  }
  int n = 0;
  for (int g = 0; g < nv; ++g) n += used[g] && !folded[g] && std::abs(sum[g] - m.vertex_expected_sum[g]) > 0.25 * M_PI;
  return n;
}

}  // namespace

namespace {

// Per vertex group: round((angle sum - expected) / 2 pi); 0 for unused groups.
std::vector<int> group_turns(const UntangleMesh& m, const VectorXd& x) {
  const int nv = static_cast<int>(m.vertex_expected_sum.size());
  std::vector<double> sum(nv, 0.0);
  std::vector<char> used(nv, 0);
  for (int f = 0; f < static_cast<int>(m.faces.size()); ++f) {
    const auto& v = m.faces[f];
    for (int c = 0; c < 3; ++c) {
      const int g = m.corner_vertex[3 * f + c];
      const Vector2d p0 = point(x, v[c]);
      const Vector2d e1 = point(x, v[(c + 1) % 3]) - p0, e2 = point(x, v[(c + 2) % 3]) - p0;
      sum[g] += std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
      used[g] = 1;
    }
  }
  std::vector<int> turns(nv, 0);
  for (int g = 0; g < nv; ++g)
    if (used[g]) turns[g] = static_cast<int>(std::lround((sum[g] - m.vertex_expected_sum[g]) / (2 * M_PI)));
  return turns;
}

}  // namespace

std::string UntangleReport::summary() const {
  std::ostringstream os;
  os << "untangle: " << flips_before << " -> " << flips_after << " non-positive faces";
  if (stuck_faces > 0) os << " (" << stuck_faces << " without freedom)";
  if (wrong_angle_sums_before + wrong_angle_sums_after > 0)
    os << ", fold-free vertices with a wrong angle sum " << wrong_angle_sums_before << " -> " << wrong_angle_sums_after;
  if (locked_faces > 0) os << " (" << locked_faces << " locked by the constraints)";
  for (const auto& p : passes)
    os << "; " << p.region << ": " << p.free_variables << " vars, " << p.active_faces << " faces, "
       << p.outer_iterations << " outer / " << p.lbfgs_iterations << " lbfgs its -> " << p.flips_after
       << (p.winding_retries ? " after " + std::to_string(p.winding_retries) + " winding retries" : "")
       << (p.harmonic_restart ? " (Tutte restart)" : "") << (p.undone ? " (undone)" : "");
  os << "; " << seconds << " s";
  return os.str();
}

UntangleReport untangle(const UntangleMesh& mesh, const SpMat& t, const VectorXd& x0, VectorXd& y,
                        const UntangleOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const int np = mesh.num_points, nf = static_cast<int>(mesh.faces.size());
  if (t.rows() != 2 * np || x0.size() != 2 * np || y.size() != t.cols())
    throw core::Error(core::ErrorCode::internal, "untangle: sizes of t, x0, y do not match the points");
  UntangleReport rep;
  VectorXd x = t * y + x0;
  std::vector<int> bad = non_positive_faces(mesh, x);
  rep.flips_before = static_cast<int>(bad.size());
  if (!mesh.corner_vertex.empty() && mesh.corner_vertex.size() != 3 * mesh.faces.size())
    throw core::Error(core::ErrorCode::internal, "untangle: corner_vertex needs 3 entries per face");
  int wrong = wrong_angle_sums(mesh, x);
  rep.wrong_angle_sums_before = wrong;
  auto all_min_det = [&]() {
    double md = 1e300;
    for (int f = 0; f < nf; ++f) md = std::min(md, face_det(mesh, f, x));
    return nf ? md : 0.0;
  };
  rep.min_det_before = all_min_det();
  const SpMat tr = t.transpose();  // column-major transpose = row access of t
  std::vector<char> point_free(np, 0);
  for (int p = 0; p < np; ++p)
    for (int k = 0; k < 2; ++k) point_free[p] |= SpMat::InnerIterator(tr, 2 * p + k) ? 1 : 0;
  std::vector<std::vector<int>> point_faces(np);
  for (int f = 0; f < nf; ++f)
    for (const int p : mesh.faces[f]) point_faces[p].push_back(f);
  double mean_edge = 0.0;
  for (int f = 0; f < nf; ++f) mean_edge += std::sqrt(2.0 * mesh.ref_area[f]);
  mean_edge = nf ? mean_edge / nf : 1.0;

  auto count_stuck = [&]() {
    int n = 0;
    for (const int f : bad) {
      bool any = false;
      for (const int p : mesh.faces[f]) any |= point_free[p] != 0;
      n += !any;
    }
    return n;
  };

  size_t last_cols = 0;
  // Faces whose orientation the constraints lock: no random move of their reduced variables gives
  // det > 0 (e.g. all three points forced onto one iso-line by alignment rows).
  unsigned state = 12345u;
  auto rnd = [&]() {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) * (1.0 / 16777216.0) * 2.0 - 1.0;
  };
  auto count_locked = [&]() {
  int n = 0;
  for (const int f : bad) {
    std::vector<std::pair<int, std::array<double, 6>>> cols;  // column -> its coefficients on the 6 coords
    for (int c = 0; c < 3; ++c)
      for (int kk = 0; kk < 2; ++kk)
        for (SpMat::InnerIterator it(tr, 2 * mesh.faces[f][c] + kk); it; ++it) {
          auto pos = std::find_if(cols.begin(), cols.end(), [&](const auto& q) { return q.first == it.index(); });
          if (pos == cols.end()) {
            cols.push_back({static_cast<int>(it.index()), {0, 0, 0, 0, 0, 0}});
            pos = cols.end() - 1;
          }
          pos->second[2 * c + kk] += it.value();
        }
    if (cols.empty()) continue;
    bool can_be_positive = false;
    for (int trial = 0; trial < 16 && !can_be_positive; ++trial) {
      std::array<double, 6> q;
      for (int c = 0; c < 3; ++c)
        for (int kk = 0; kk < 2; ++kk) q[2 * c + kk] = x[2 * mesh.faces[f][c] + kk];
      for (const auto& [col, coef] : cols) {
        const double d = 10.0 * mean_edge * rnd();
        for (int i = 0; i < 6; ++i) q[i] += coef[i] * d;
      }
      const double det = (q[2] - q[0]) * (q[5] - q[1]) - (q[3] - q[1]) * (q[4] - q[0]);
      can_be_positive = det > 1e-9 * mean_edge * mean_edge;
    }
    n += !can_be_positive;
  }
  return n;
  };
  std::vector<int> rings = opt.rings;
  if (opt.global_pass) rings.push_back(-1);
  for (const int k : rings) {
    if (bad.empty()) break;
    if (count_locked() == static_cast<int>(bad.size())) break;
    // Region: k-ring of the points of the bad faces (k < 0: everything).
    std::vector<char> in_region(np, k < 0 ? 1 : 0);
    if (k >= 0) {
      std::vector<int> front;
      for (const int f : bad)
        for (const int p : mesh.faces[f])
          if (!in_region[p]) in_region[p] = 1, front.push_back(p);
      for (int ring = 0; ring < k; ++ring) {
        std::vector<int> next;
        for (const int p : front)
          for (const int f : point_faces[p])
            for (const int q : mesh.faces[f])
              if (!in_region[q]) in_region[q] = 1, next.push_back(q);
        front.swap(next);
      }
    }
    // Reduced variables of the region, the points they move, and the faces touching those points.
    std::vector<char> col_on(t.cols(), 0);
    for (int p = 0; p < np; ++p) {
      if (!in_region[p]) continue;
      for (int kk = 0; kk < 2; ++kk)
        for (SpMat::InnerIterator it(tr, 2 * p + kk); it; ++it) col_on[it.index()] = 1;
    }
    std::vector<int> cols;
    for (int j = 0; j < t.cols(); ++j)
      if (col_on[j]) cols.push_back(j);
    if (cols.empty() || cols.size() == last_cols) continue;  // empty, or the same region as the last pass
    last_cols = cols.size();
    Sub s;
    s.mesh = &mesh;
    s.theta = opt.theta;
    std::vector<Eigen::Triplet<double>> trip;
    std::vector<char> moved(np, 0);
    for (size_t i = 0; i < cols.size(); ++i)
      for (SpMat::InnerIterator it(t, cols[i]); it; ++it) {
        trip.emplace_back(it.row(), static_cast<int>(i), it.value());
        moved[it.row() / 2] = 1;
      }
    s.ts.resize(t.rows(), static_cast<int>(cols.size()));
    s.ts.setFromTriplets(trip.begin(), trip.end());
    std::vector<char> face_on(nf, 0);
    for (int p = 0; p < np; ++p)
      if (moved[p])
        for (const int f : point_faces[p]) face_on[f] = 1;
    for (int f = 0; f < nf; ++f)
      if (face_on[f]) s.faces.push_back(f), s.total_area += mesh.ref_area[f];
    const VectorXd y_before = y;
    const size_t bad_before = bad.size();
    PassResult pr = run_pass(s, y, cols, t, x0, 0.5 * mean_edge, opt);
    x = t * y + x0;
    bad = non_positive_faces(mesh, x);
    int wrong_now = wrong_angle_sums(mesh, x);
    // Winding repair: a vertex that gained a turn it did not lack (fold-free with a sum 2 pi too
    // large, e.g. a neighbour of a cone that wrapped around it instead of the cone unfolding) is
    // pinned to its position before the pass, and the pass is rerun from there.
    int retries = 0;
    if (wrong_now > wrong && !mesh.corner_vertex.empty()) {
      const VectorXd x_before = t * y_before + x0;
      const std::vector<int> turns_before = group_turns(mesh, x_before);
      std::vector<char> pinned(np, 0);
      s.anchor_pos = x_before;
      s.anchor_weight = 10.0 / (mean_edge * mean_edge);
      for (; retries < opt.max_winding_retries && wrong_now > wrong; ++retries) {
        const std::vector<int> turns = group_turns(mesh, x);
        int added = 0;
        for (int f = 0; f < nf; ++f)
          for (int c = 0; c < 3; ++c) {
            const int g = mesh.corner_vertex[3 * f + c], q = mesh.faces[f][c];
            if (turns[g] > std::max(turns_before[g], 0) && !pinned[q]) pinned[q] = 1, s.anchors.push_back(q), ++added;
          }
        if (added == 0) break;
        y = y_before;
        const PassResult pr2 = run_pass(s, y, cols, t, x0, 0.5 * mean_edge, opt);
        pr.outer += pr2.outer;
        pr.lbfgs += pr2.lbfgs;
        x = t * y + x0;
        bad = non_positive_faces(mesh, x);
        wrong_now = wrong_angle_sums(mesh, x);
      }
    }
    // Tutte restart: the pass left folds or moved a winding; re-embed the region harmonically with
    // its surroundings fixed and run the pass again from there (QUANTIZE_EXTRACT.md 7 level 1).
    bool restarted = false;
    if (opt.harmonic_restart && (wrong_now > wrong || !bad.empty())) {
      const VectorXd y_pass = y;
      const int bad_pass = static_cast<int>(bad.size()), wrong_pass = wrong_now;
      y = y_before;
      Sub sh = s;
      sh.anchors.clear();
      harmonic_restart(sh, y, cols, t, x0);
      const PassResult pr3 = run_pass(sh, y, cols, t, x0, 0.5 * mean_edge, opt);
      pr.outer += pr3.outer;
      pr.lbfgs += pr3.lbfgs;
      x = t * y + x0;
      bad = non_positive_faces(mesh, x);
      wrong_now = wrong_angle_sums(mesh, x);
      const bool better = wrong_now <= wrong && (wrong_pass > wrong || static_cast<int>(bad.size()) < bad_pass);
      if (better) {
        restarted = true;
      } else {
        y = y_pass;
        x = t * y + x0;
        bad = non_positive_faces(mesh, x);
        wrong_now = wrong_pass;
      }
    }
    bool undone = false;
    // never hand back more folds, or more vertices with a wrong winding, than the pass started with
    if (bad.size() > bad_before || wrong_now > wrong) {
      y = y_before;
      x = t * y + x0;
      bad = non_positive_faces(mesh, x);
      undone = true;
    } else {
      wrong = wrong_now;
    }
    UntanglePass pass;
    pass.region = k < 0 ? "global" : "ring " + std::to_string(k);
    pass.free_variables = static_cast<int>(cols.size());
    pass.active_faces = static_cast<int>(s.faces.size());
    pass.flips_after = static_cast<int>(bad.size());
    pass.wrong_angle_sums_after = wrong;
    pass.undone = undone;
    pass.winding_retries = retries;
    pass.harmonic_restart = restarted;
    pass.outer_iterations = pr.outer;
    pass.lbfgs_iterations = pr.lbfgs;
    rep.passes.push_back(pass);
  }
  rep.flips_after = static_cast<int>(bad.size());
  rep.wrong_angle_sums_after = wrong;
  rep.stuck_faces = count_stuck();
  rep.locked_faces = count_locked();
  rep.min_det_after = all_min_det();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace rsp::quantize

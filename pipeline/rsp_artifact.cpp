#include "pipeline/rsp_artifact.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include "pipeline/binary_io.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'R', 'S', 'P', 'S', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr const char* kFile = "rsp_solution.bin";

void expect_finite(ByteReader& r, const std::vector<double>& v, const char* field) {
  for (double x : v) {
    if (!std::isfinite(x)) r.fail(std::string(field) + " holds a non-finite value");
  }
}

std::uint8_t get_bool(ByteReader& r, const char* field) {
  const auto b = r.get<std::uint8_t>(field);
  if (b > 1) r.fail(std::string(field) + " holds a value other than 0 or 1");
  return b;
}

}  // namespace

void write_rsp_artifact_file(const std::string& path, const stages::RspSolution& s) {
  ByteWriter w;
  w.put_header(kMagic, kFormat);
  w.put_vector<double>(s.u);
  w.put_vector<double>(s.v);
  w.put_vector<double>(s.theta);
  w.put(std::int64_t(s.log.size()));
  for (const auto& it : s.log) {
    w.put(std::int32_t(it.iteration));
    for (double x : {it.max_residual, it.grad_lagrangian, it.kkt_residual, it.step, it.objective, it.seconds}) w.put(x);
    w.put(std::uint8_t(it.merit ? 1 : 0));
    w.put(it.extra_proximal);
  }
  w.put(std::uint8_t(s.converged ? 1 : 0));
  w.put(std::int32_t(s.iterations));
  w.put(s.max_residual);
  w.put(s.grad_lagrangian);
  w.put(s.objective);
  for (int n : {s.num_unknowns, s.num_residual_rows, s.num_linear_rows, s.num_fixed_faces, s.num_pinned_odd_cones})
    w.put(std::int32_t(n));
  w.put(std::uint8_t(s.gauge_u ? 1 : 0));
  w.put_vector<std::uint8_t>(std::vector<char>(s.linear_solver.begin(), s.linear_solver.end()));
  w.put(std::int32_t(s.lu_fallbacks));
  w.put(std::int32_t(s.merit_steps));
  w.put(s.seconds);
  w.write_file(path);
}

stages::RspSolution read_rsp_artifact_file(const std::string& path) {
  ByteReader r(path, "rsp solution artifact");
  r.expect_header(kMagic, kFormat);
  stages::RspSolution s;
  s.u = r.get_vector<double, double>("u");
  s.v = r.get_vector<double, double>("v");
  s.theta = r.get_vector<double, double>("theta");
  const auto n = r.get<std::int64_t>("log length");
  if (n < 0 || n > 10'000'000) r.fail("bad length of log");
  s.log.resize(static_cast<std::size_t>(n));
  for (auto& it : s.log) {
    it.iteration = r.get<std::int32_t>("log iteration");
    for (double* x : {&it.max_residual, &it.grad_lagrangian, &it.kkt_residual, &it.step, &it.objective, &it.seconds})
      *x = r.get<double>("log values");
    it.merit = get_bool(r, "log merit") != 0;
    it.extra_proximal = r.get<double>("log extra_proximal");
  }
  s.converged = get_bool(r, "converged") != 0;
  s.iterations = r.get<std::int32_t>("iterations");
  s.max_residual = r.get<double>("max_residual");
  s.grad_lagrangian = r.get<double>("grad_lagrangian");
  s.objective = r.get<double>("objective");
  for (int* x : {&s.num_unknowns, &s.num_residual_rows, &s.num_linear_rows, &s.num_fixed_faces, &s.num_pinned_odd_cones})
    *x = r.get<std::int32_t>("row counts");
  s.gauge_u = get_bool(r, "gauge_u") != 0;
  const auto name = r.get_vector<std::uint8_t, char>("linear_solver");
  s.linear_solver.assign(name.begin(), name.end());
  s.lu_fallbacks = r.get<std::int32_t>("lu_fallbacks");
  s.merit_steps = r.get<std::int32_t>("merit_steps");
  s.seconds = r.get<double>("seconds");
  r.expect_end();

  if (s.v.size() != s.u.size()) r.fail("v has the wrong length");
  if (s.num_unknowns != int(2 * s.u.size() + s.theta.size())) r.fail("num_unknowns does not match u, v, theta");
  expect_finite(r, s.u, "u");
  expect_finite(r, s.v, "v");
  expect_finite(r, s.theta, "theta");
  if (s.iterations < 0 || std::size_t(s.iterations) != s.log.size()) r.fail("iterations does not match the log");
  for (std::size_t i = 0; i < s.log.size(); ++i) {
    if (s.log[i].iteration != int(i) + 1) r.fail("log iterations not numbered 1, 2, ...");
  }
  if (s.lu_fallbacks < 0 || s.merit_steps < 0 || s.num_pinned_odd_cones < 0 || s.num_residual_rows < 0 || s.num_linear_rows < 0 || s.num_fixed_faces < 0)
    r.fail("negative count");
  return s;
}

Json rsp_log_json(const std::vector<stages::RspIteration>& log) {
  Json a = Json::array();
  for (const auto& it : log) {
    a.push_back({{"iteration", it.iteration},
                 {"max_residual", it.max_residual},
                 {"grad_lagrangian", it.grad_lagrangian},
                 {"kkt_residual", it.kkt_residual},
                 {"step", it.step},
                 {"objective", it.objective},
                 {"seconds", it.seconds},
                 {"merit", it.merit},
                 {"extra_proximal", it.extra_proximal}});
  }
  return a;
}

ArtifactCodec rsp_artifact_codec() {
  ArtifactCodec c;
  c.type = kRspArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<RspArtifact>&>(a).value;
    write_rsp_artifact_file((fs::path(dir) / kFile).string(), typed.solution);
    return std::vector<std::string>{kFile};
  };
  c.load = [](const std::string& dir) {
    return make_artifact(RspArtifact{read_rsp_artifact_file((fs::path(dir) / kFile).string())});
  };
  // No write_output: u, v, theta are not a mesh.
  return c;
}

}  // namespace rsp::pipeline

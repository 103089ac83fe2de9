#include "benchmarks/batch/gate.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace rsp::pipeline::bench {
using core::Error;
using core::ErrorCode;

Json GateResult::to_json() const {
  return {{"passed", passed}, {"checked_models", checked_models}, {"failures", failures}};
}

std::vector<ModelThresholds> parse_gate_thresholds(const Json& j, const std::string& source) {
  if (!j.is_object() || !j.contains("models") || !j["models"].is_object() || j["models"].empty())
    throw Error(ErrorCode::bad_config, source + ": expected an object with a non-empty \"models\" object");
  std::vector<ModelThresholds> out;
  for (auto it = j["models"].begin(); it != j["models"].end(); ++it) {
    ModelThresholds t;
    t.model = it.key();
    if (!it->is_object()) throw Error(ErrorCode::bad_config, source + ": models." + t.model + " must be an object");
    for (auto k = it->begin(); k != it->end(); ++k) {
      const std::string where = source + ": models." + t.model + "." + k.key();
      const std::string& key = k.key();
      double* field = key == "median" ? &t.median : key == "mean" ? &t.mean : key == "p95" ? &t.p95
                    : key == "max" ? &t.max : key == "hausdorff" ? &t.hausdorff : nullptr;
      double* count = key == "max_rsp_iterations" ? &t.max_rsp_iterations
                    : key == "max_integrate_flips" ? &t.max_integrate_flips
                    : key == "min_quads" ? &t.min_quads : key == "max_quads" ? &t.max_quads : nullptr;
      if (key == "min_scaled_jacobian") {
        if (!k->is_number() || k->get<double>() < -1 || k->get<double>() > 1)
          throw Error(ErrorCode::bad_config, where + ": must be a number in [-1, 1]");
        t.min_scaled_jacobian = k->get<double>();
        continue;
      }
      if (count) {
        if (!k->is_number() || k->get<double>() < 0 || k->get<double>() != std::floor(k->get<double>()))
          throw Error(ErrorCode::bad_config, where + ": must be a non-negative integer");
        *count = k->get<double>();
        continue;
      }
      if (!field) {
        if (key.rfind("measured", 0) == 0 || key == "note") continue;  // documentation keys
        throw Error(ErrorCode::bad_config, where + ": unknown key (known: median, mean, p95, max, hausdorff, "
                                                   "max_rsp_iterations, max_integrate_flips, min_quads, max_quads, "
                                                   "min_scaled_jacobian)");
      }
      if (!k->is_number() || k->get<double>() <= 0)
        throw Error(ErrorCode::bad_config, where + ": must be a positive number");
      *field = k->get<double>();
    }
    out.push_back(t);
  }
  return out;
}

std::vector<ModelThresholds> read_gate_thresholds(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::missing_input, "cannot read gate thresholds " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_gate_thresholds(parse_json_strict(ss.str(), path), path);
}

GateResult evaluate_gate(const Summary& s, const std::vector<ModelThresholds>& thresholds) {
  GateResult g;
  for (const auto& t : thresholds) {
    ++g.checked_models;
    const Row* r = s.find(t.model, kOurs);
    if (!r) {
      g.failures.push_back(t.model + ": not in the run");
      continue;
    }
    if (!r->ok()) {
      g.failures.push_back(t.model + ": " + r->status + (r->stage.empty() ? "" : " in " + r->stage) +
                           (r->message.empty() ? "" : ": " + r->message.substr(0, 200)));
      continue;
    }
    if (!r->valid_quad_mesh) g.failures.push_back(t.model + ": output is not a valid pure quad mesh (" + r->mesh_check + ")");
    if (r->num("quad_fraction") < 1.0) g.failures.push_back(t.model + ": quad fraction " + std::to_string(r->num("quad_fraction")) + " < 1");
    if (r->num("euler_input") != r->num("euler_output"))
      g.failures.push_back(t.model + ": Euler characteristic " + std::to_string(static_cast<int>(r->num("euler_input"))) +
                           " -> " + std::to_string(static_cast<int>(r->num("euler_output"))));
    auto check = [&](const char* name, double value, double limit) {
      if (limit < 0) return;
      if (std::isnan(value) || value > limit) {
        std::ostringstream m;
        m << t.model << ": corner-angle " << name << " " << value << " > threshold " << limit;
        g.failures.push_back(m.str());
      }
    };
    check("median", r->angle("median"), t.median);
    check("mean", r->angle("mean"), t.mean);
    check("p95", r->angle("p95"), t.p95);
    check("max", r->angle("max"), t.max);
    auto count_at_most = [&](const char* what, double value, double limit) {
      if (limit < 0) return;
      if (std::isnan(value) || value > limit) {
        std::ostringstream m;
        m << t.model << ": " << what << " " << value << " > " << limit;
        g.failures.push_back(m.str());
      }
    };
    count_at_most("rsp Newton iterations", r->fact("rsp_iterations"), t.max_rsp_iterations);
    count_at_most("flipped triangles after integrate", r->fact("integrate_flips"), t.max_integrate_flips);
    count_at_most("quads", r->num("num_faces"), t.max_quads);
    auto at_least = [&](const char* what, double value, double limit, bool checked) {
      if (checked && !(value >= limit)) {
        std::ostringstream m;
        m << t.model << ": " << what << " " << value << " < " << limit;
        g.failures.push_back(m.str());
      }
    };
    at_least("quads", r->num("num_faces"), t.min_quads, t.min_quads >= 0);
    at_least("scaled Jacobian min", r->num("scaled_jacobian_min"), t.min_scaled_jacobian, t.min_scaled_jacobian >= -1);
    if (t.hausdorff >= 0 && !(r->num("hausdorff") <= t.hausdorff)) {
      std::ostringstream m;
      m << t.model << ": Hausdorff " << r->num("hausdorff") << " > threshold " << t.hausdorff;
      g.failures.push_back(m.str());
    }
  }
  g.passed = g.failures.empty() && g.checked_models > 0;
  return g;
}

}  // namespace rsp::pipeline::bench

// rsp-bench aggregates, peer ratios, the quality gate and the summary files on synthetic rows.
#include <gtest/gtest.h>

#include <cmath>

#include "benchmarks/batch/gate.h"
#include "benchmarks/batch/speed.h"
#include "benchmarks/batch/summary.h"
#include "core/error.h"

namespace rsp::pipeline::bench {
namespace {

Row ok_row(const std::string& model, const std::string& tool, double median, double mean, double p95, double max,
           int faces, double hausdorff = 0.01) {
  Row r;
  r.model = model;
  r.tool = tool;
  r.status = "ok";
  r.valid_quad_mesh = true;
  r.target_faces = 1000;
  r.wall_seconds = 2.0;
  r.peak_rss_mb = 100.0;
  r.metrics = {{"num_faces", faces},
               {"quad_fraction", 1.0},
               {"interior_irregular", 8},
               {"boundary_irregular", 0},
               {"euler_input", 2},
               {"euler_output", 2},
               {"scaled_jacobian_min", 0.5},
               {"scaled_jacobian_mean", 0.9},
               {"hausdorff", hausdorff},
               {"angle_deviation_deg", {{"median", median}, {"mean", mean}, {"p95", p95}, {"max", max}}}};
  return r;
}

Row failed_row(const std::string& model, const std::string& tool, const std::string& stage) {
  Row r;
  r.model = model;
  r.tool = tool;
  r.status = "failed";
  r.stage = stage;
  r.error = "stage_failed";
  r.message = "did not converge";
  r.wall_seconds = 1.0;
  r.peak_rss_mb = 300.0;
  return r;
}

Summary three_models() {
  Summary s;
  s.models = {"A", "B", "C"};
  s.tools = {kOurs, "peer"};
  s.rows = {ok_row("A", kOurs, 1, 2, 5, 30, 1100), ok_row("A", "peer", 3, 6, 12, 60, 950, 0.02),
            ok_row("B", kOurs, 2, 4, 9, 50, 900), ok_row("B", "peer", 2, 4, 8, 40, 1000),
            failed_row("C", kOurs, "quantize"), ok_row("C", "peer", 1, 1, 2, 10, 1000)};
  finalize(s);
  return s;
}

TEST(BenchSummary, AggregatesCountFailuresAndAverageOkRows) {
  const Summary s = three_models();
  ASSERT_EQ(s.aggregates.size(), 2u);
  const ToolAggregate& o = s.aggregates[0];
  EXPECT_EQ(o.tool, kOurs);
  EXPECT_EQ(o.models, 3);
  EXPECT_EQ(o.ok, 2);
  EXPECT_NEAR(o.success_rate, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(o.mean_of_means, 3.0, 1e-12);
  EXPECT_NEAR(o.mean_of_medians, 1.5, 1e-12);
  EXPECT_NEAR(o.mean_of_p95, 7.0, 1e-12);
  EXPECT_DOUBLE_EQ(o.worst_max, 50.0);
  EXPECT_EQ(o.worst_max_model, "B");
  EXPECT_NEAR(o.mean_face_ratio, 1.0, 1e-12);  // (1.1 + 0.9) / 2
  EXPECT_DOUBLE_EQ(o.max_peak_rss_mb, 300.0);  // the failed run counts for memory and time
  EXPECT_DOUBLE_EQ(o.total_wall_seconds, 5.0);
  const ToolAggregate& p = s.aggregates[1];
  EXPECT_EQ(p.ok, 3);
  EXPECT_DOUBLE_EQ(p.success_rate, 1.0);
  EXPECT_NEAR(p.mean_of_means, 11.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.worst_hausdorff, 0.02);
}

TEST(BenchSummary, RatiosUseOnlyModelsWhereBothSucceeded) {
  const Summary s = three_models();
  EXPECT_DOUBLE_EQ(mean_deviation_ratio(s.find("A", "peer"), s.find("A", kOurs)), 3.0);
  EXPECT_DOUBLE_EQ(mean_deviation_ratio(s.find("B", "peer"), s.find("B", kOurs)), 1.0);
  EXPECT_TRUE(std::isnan(mean_deviation_ratio(s.find("C", "peer"), s.find("C", kOurs))));
  ASSERT_EQ(s.ratios.size(), 1u);
  EXPECT_EQ(s.ratios[0].common_models, 2);
  EXPECT_NEAR(s.ratios[0].ratio_of_mean_of_means, 10.0 / 6.0, 1e-12);
  EXPECT_NEAR(s.ratios[0].geometric_mean_ratio, std::sqrt(3.0), 1e-12);
}

TEST(BenchSummary, SkippedRowsDoNotCountAsAttempts) {
  Summary s;
  s.models = {"A", "B"};
  s.tools = {kOurs, "gone"};
  s.rows = {ok_row("A", kOurs, 1, 2, 3, 4, 1000), failed_row("B", kOurs, "rsp"), skipped_row("A", "gone", "skipped: x not found"),
            skipped_row("B", "gone", "skipped: x not found")};
  finalize(s);
  EXPECT_EQ(s.aggregates[1].skipped, 2);
  EXPECT_EQ(s.aggregates[1].ok, 0);
  EXPECT_DOUBLE_EQ(s.aggregates[1].success_rate, 0.0);
  EXPECT_EQ(s.ratios[0].common_models, 0);
}

TEST(BenchSummary, FilesHoldEveryRowTheFailureAndTheAggregates) {
  const Summary s = three_models();
  const std::string md = summary_markdown(s, "t");
  EXPECT_NE(md.find("| C | rsp-remesh | failed in quantize |"), std::string::npos);
  EXPECT_NE(md.find("stage_failed: did not converge"), std::string::npos);
  EXPECT_NE(md.find("| A | 1000 | 2.00 (1100 q) | 6.00 (950 q) | 3.00 |"), std::string::npos);
  EXPECT_NE(md.find("| rsp-remesh | 3 | 2 | 67% | 1.50 | 3.00 |"), std::string::npos);
  const std::string csv = summary_csv(s);
  EXPECT_NE(csv.find("C,rsp-remesh,failed,quantize,stage_failed,"), std::string::npos);
  EXPECT_NE(csv.find("A,peer,ok,,,950,1000,1,8,3,6,12,60,"), std::string::npos);
  const Json j = summary_json(s);
  ASSERT_EQ(j["rows"].size(), 6u);
  EXPECT_EQ(j["rows"][4]["stage"], "quantize");
  EXPECT_DOUBLE_EQ(j["rows"][1]["ratio_mean_to_ours"].get<double>(), 3.0);
  EXPECT_TRUE(j["rows"][5]["ratio_mean_to_ours"].is_null());
  EXPECT_DOUBLE_EQ(j["aggregates"][0]["mean_of_means"].get<double>(), 3.0);
}

TEST(BenchSummary, MergeOfTwoPartsEqualsTheWhole) {
  const Summary whole = three_models();
  Summary a = whole, b = whole;
  a.models = {"A", "B"};
  a.rows.resize(4);
  b.models = {"C"};
  b.rows = {whole.rows[4], whole.rows[5]};
  b.notes = {"peer note"};
  finalize(a);
  finalize(b);
  const Summary m = merge_summaries({summary_json(a), summary_json(b)});
  EXPECT_EQ(m.models, whole.models);
  EXPECT_EQ(m.tools, whole.tools);
  ASSERT_EQ(m.rows.size(), 6u);
  EXPECT_EQ(m.find("C", kOurs)->stage, "quantize");
  EXPECT_EQ(m.aggregates[0].ok, 2);
  EXPECT_NEAR(m.aggregates[0].success_rate, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.aggregates[1].mean_of_means, 11.0 / 3.0, 1e-12);
  EXPECT_EQ(m.notes, std::vector<std::string>{"peer note"});
  EXPECT_EQ(summary_csv(m), summary_csv(whole));
}

TEST(BenchSummary, MergeCombinesOursOnlyAndPeersOnlyRunsAndLaterRowsReplaceEarlierOnes) {
  const Summary whole = three_models();
  Summary ours = whole, peers = whole, rerun = whole;
  ours.rows.clear();
  peers.rows.clear();
  for (const Row& r : whole.rows) (r.tool == kOurs ? ours : peers).rows.push_back(r);
  ours.tools = {kOurs};
  finalize(ours);
  finalize(peers);
  // A re-run of ours on model C only, now successful.
  rerun.models = {"C"};
  rerun.tools = {kOurs};
  rerun.rows = {*whole.find("A", kOurs)};
  rerun.rows[0].model = "C";
  finalize(rerun);
  const Summary m = merge_summaries({summary_json(ours), summary_json(peers)});
  EXPECT_EQ(m.models, whole.models);
  ASSERT_EQ(m.rows.size(), whole.rows.size());
  EXPECT_EQ(m.aggregates[0].ok, 2);
  EXPECT_NEAR(m.aggregates[1].mean_of_means, 11.0 / 3.0, 1e-12);
  const Summary m2 = merge_summaries({summary_json(ours), summary_json(peers), summary_json(rerun)});
  ASSERT_EQ(m2.rows.size(), whole.rows.size());  // C's row of ours replaced, C's peer row kept
  ASSERT_NE(m2.find("C", kOurs), nullptr);
  EXPECT_EQ(m2.find("C", kOurs)->status, whole.find("A", kOurs)->status);
  EXPECT_NE(m2.find("C", "peer"), nullptr);
  EXPECT_EQ(m2.aggregates[0].ok, 3);
}

TEST(BenchGate, PassesUnderThresholdsAndNamesEveryViolation) {
  Summary s = three_models();
  const auto th = parse_gate_thresholds(Json::parse(R"({"models": {"A": {"median": 1.5, "mean": 2.5, "p95": 6, "max": 31},
                                                              "B": {"mean": 4.5, "measured_mean": 4.0}}})"), "g.json");
  ASSERT_EQ(th.size(), 2u);
  GateResult g = evaluate_gate(s, th);
  EXPECT_TRUE(g.passed);
  EXPECT_EQ(g.checked_models, 2);
  EXPECT_TRUE(g.failures.empty());

  auto tight = parse_gate_thresholds(Json::parse(R"({"models": {"A": {"mean": 1.9, "max": 20}, "C": {"mean": 9}, "Z": {}}})"), "g.json");
  g = evaluate_gate(s, tight);
  EXPECT_FALSE(g.passed);
  ASSERT_EQ(g.failures.size(), 4u);
  EXPECT_EQ(g.failures[0], "A: corner-angle mean 2 > threshold 1.9");
  EXPECT_EQ(g.failures[1], "A: corner-angle max 30 > threshold 20");
  EXPECT_EQ(g.failures[2].rfind("C: failed in quantize: did not converge", 0), 0u);
  EXPECT_EQ(g.failures[3], "Z: not in the run");
}

TEST(BenchGate, StageCountsQuadRangeAndScaledJacobian) {
  Summary s = three_models();
  s.rows[0].stage_facts = {{"rsp_iterations", 9}, {"integrate_flips", 2}};  // A: 1100 quads, SJ min 0.5
  const auto ok = parse_gate_thresholds(
      Json::parse(R"({"models": {"A": {"max_rsp_iterations": 9, "max_integrate_flips": 2, "min_quads": 1100,
                                       "max_quads": 1100, "min_scaled_jacobian": 0.5}}})"), "g.json");
  EXPECT_TRUE(evaluate_gate(s, ok).passed);
  const auto tight = parse_gate_thresholds(
      Json::parse(R"({"models": {"A": {"max_rsp_iterations": 8, "max_integrate_flips": 1, "min_quads": 1101,
                                       "min_scaled_jacobian": 0.6},
                                 "B": {"max_rsp_iterations": 20, "max_quads": 899}}})"), "g.json");
  const GateResult g = evaluate_gate(s, tight);
  EXPECT_FALSE(g.passed);
  ASSERT_EQ(g.failures.size(), 6u);
  EXPECT_EQ(g.failures[0], "A: rsp Newton iterations 9 > 8");
  EXPECT_EQ(g.failures[1], "A: flipped triangles after integrate 2 > 1");
  EXPECT_EQ(g.failures[2], "A: quads 1100 < 1101");
  EXPECT_EQ(g.failures[3], "A: scaled Jacobian min 0.5 < 0.6");
  EXPECT_EQ(g.failures[4], "B: rsp Newton iterations nan > 20");  // no rsp summary: not a pass
  EXPECT_EQ(g.failures[5], "B: quads 900 > 899");
  EXPECT_THROW(parse_gate_thresholds(Json::parse(R"({"models": {"A": {"max_integrate_flips": 1.5}}})"), "g.json"),
               core::Error);
  EXPECT_THROW(parse_gate_thresholds(Json::parse(R"({"models": {"A": {"min_scaled_jacobian": 2}}})"), "g.json"),
               core::Error);
}

TEST(BenchGate, InvalidMeshOrChangedTopologyFails) {
  Summary s = three_models();
  s.rows[0].valid_quad_mesh = false;
  s.rows[0].mesh_check = "2 non-quad faces";
  s.rows[2].metrics["euler_output"] = 0;
  s.rows[2].metrics["quad_fraction"] = 0.99;
  const auto th = parse_gate_thresholds(Json::parse(R"({"models": {"A": {"mean": 10}, "B": {"mean": 10}}})"), "g.json");
  const GateResult g = evaluate_gate(s, th);
  EXPECT_FALSE(g.passed);
  ASSERT_EQ(g.failures.size(), 3u);
  EXPECT_NE(g.failures[0].find("A: output is not a valid pure quad mesh (2 non-quad faces)"), std::string::npos);
  EXPECT_NE(g.failures[1].find("B: quad fraction 0.99"), std::string::npos);
  EXPECT_EQ(g.failures[2], "B: Euler characteristic 2 -> 0");
}

TEST(BenchGate, ThresholdFileErrorsNameTheKey) {
  EXPECT_THROW(parse_gate_thresholds(Json::parse(R"({"models": {}})"), "g.json"), core::Error);
  try {
    parse_gate_thresholds(Json::parse(R"({"models": {"A": {"meen": 3}}})"), "g.json");
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("g.json: models.A.meen: unknown key"), std::string::npos);
  }
  EXPECT_THROW(parse_gate_thresholds(Json::parse(R"({"models": {"A": {"mean": -1}}})"), "g.json"), core::Error);
}

TEST(BenchSpeed, GrowthExponentIsTheLogLogSlope) {
  std::vector<double> n = {5000, 20000, 50000, 100000}, t;
  for (double x : n) t.push_back(3e-6 * std::pow(x, 1.37));
  EXPECT_NEAR(growth_exponent(n, t), 1.37, 1e-12);
  t[1] = std::nan("");  // a failed size is left out
  EXPECT_NEAR(growth_exponent(n, t), 1.37, 1e-12);
  EXPECT_TRUE(std::isnan(growth_exponent({5000}, {1.0})));
}

}  // namespace
}  // namespace rsp::pipeline::bench

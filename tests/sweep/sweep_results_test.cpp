// cohandle results on hand-written sweep folders, so the figures are known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/sweep/sweep_results.h"
#include "support/test_support.h"

using namespace cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

// A run folder as `cohandle sweep` leaves it: point.json and, when ok, results.json.
void write_run(const TempDir& dir, const std::string& folder, int point, int seed, const nlohmann::json& values,
               const std::string& status, const nlohmann::json& metrics, double segment_seconds) {
  nlohmann::json p = {{"index", 0}, {"point", point}, {"values", values}, {"seed", seed}, {"status", status},
                      {"error", status == "ok" ? "" : "segment failed, on purpose"}, {"seconds", 1.0}};
  write_file(dir / (folder + "/point.json"), p.dump());
  if (status != "ok") return;
  nlohmann::json r = {{"metrics", metrics},
                      {"seed", seed},
                      {"stages", {{{"stage", "collection"}, {"seconds", 0.25}}, {{"stage", "segment"}, {"seconds", segment_seconds}}}},
                      {"seconds", 0.25 + segment_seconds}};
  write_file(dir / (folder + "/results.json"), r.dump());
}

// Two points (gmm, cms) repeated 3 times; one gmm run failed.
void write_repeated_sweep(const TempDir& dir) {
  nlohmann::json runs = nlohmann::json::array();
  const std::vector<std::string> plugins = {"gmm", "cms"};
  const double accuracy[2][3] = {{0.5, 0.7, 0.0}, {0.9, 0.8, 1.0}};
  int index = 0;
  for (int p = 0; p < 2; ++p) {
    for (int k = 0; k < 3; ++k, ++index) {
      std::string folder = "00" + std::to_string(index) + "-abcd000" + std::to_string(index);
      nlohmann::json values = {{"stages.cluster.plugin", plugins[p]}};
      std::string status = p == 0 && k == 2 ? "failed" : "ok";
      nlohmann::json metrics = {{"cluster.accuracy", accuracy[p][k]}, {"collection.shapes", 4}};
      if (p == 1) metrics["cluster.extra"] = "x";  // a metric only some runs have
      write_run(dir, folder, p, 1 + k, values, status, metrics, 0.5 * (k + 1));
      runs.push_back({{"folder", folder}, {"point", p}, {"repeat", k}, {"values", values}, {"seed", 1 + k},
                      {"status", status}, {"error", status == "ok" ? "" : "segment failed, on purpose"}});
    }
  }
  nlohmann::json sweep = {{"name", "rep"}, {"keys", {"stages.cluster.plugin"}}, {"repeat", 3}, {"runs", runs}};
  write_file(dir / "sweep.json", sweep.dump());
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') field += '"', ++i;
        else if (c == '"') quoted = false;
        else field += c;
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        fields.push_back(field);
        field.clear();
      } else {
        field += c;
      }
    }
    fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<std::size_t>(it - header.begin());
}

}  // namespace

TEST(SweepResults, summarize_gives_mean_sample_std_and_count) {
  FigureSummary s = summarize({0.9, 0.8, 1.0});
  EXPECT_NEAR(s.mean, 0.9, 1e-12);
  EXPECT_NEAR(s.std, 0.1, 1e-12);
  EXPECT_EQ(s.n, 3);
  EXPECT_EQ(summarize({2.0}).std, 0.0);
  EXPECT_EQ(summarize({}).n, 0);
}

TEST(SweepResults, repeated_points_are_grouped_with_mean_and_std_of_ok_runs) {
  TempDir dir;
  write_repeated_sweep(dir);
  SweepResults r = read_sweep_results(dir.path().string());
  ASSERT_EQ(r.runs.size(), 6u);
  EXPECT_EQ(r.repeat, 3);

  auto rows = parse_csv(format_sweep_results(r, ResultsFormat::Csv));
  ASSERT_EQ(rows.size(), 3u);  // header + 2 points
  const auto& h = rows[0];
  EXPECT_EQ(h[0], "point");
  EXPECT_EQ(h[1], "stages.cluster.plugin");
  EXPECT_EQ(rows[1][column(h, "n")], "2");
  EXPECT_EQ(rows[1][column(h, "status")], "2/3 ok");
  EXPECT_EQ(rows[2][column(h, "status")], "ok");
  EXPECT_NEAR(std::stod(rows[1][column(h, "cluster.accuracy.mean")]), 0.6, 1e-12);
  EXPECT_NEAR(std::stod(rows[1][column(h, "cluster.accuracy.std")]), std::sqrt(0.02), 1e-12);
  EXPECT_NEAR(std::stod(rows[2][column(h, "cluster.accuracy.mean")]), 0.9, 1e-12);
  EXPECT_NEAR(std::stod(rows[2][column(h, "cluster.accuracy.std")]), 0.1, 1e-12);
  // Stage timings are averaged too: gmm's ok runs took 0.5 and 1.0 s in segment.
  EXPECT_NEAR(std::stod(rows[1][column(h, "seconds.segment.mean")]), 0.75, 1e-12);
  for (const auto& row : rows) EXPECT_EQ(row.size(), rows[0].size());

  nlohmann::json j = nlohmann::json::parse(format_sweep_results(r, ResultsFormat::Json));
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_EQ(j["points"][0]["figures"]["cluster.accuracy"]["n"], 2);
  EXPECT_NEAR(j["points"][1]["figures"]["cluster.accuracy"]["mean"].get<double>(), 0.9, 1e-12);
  EXPECT_EQ(j["runs"].size(), 6u);
  EXPECT_EQ(j["runs"][2]["status"], "failed");
  EXPECT_EQ(j["runs"][2]["error"], "segment failed, on purpose");

  // The table and markdown print "mean ± std".
  std::string md = format_sweep_results(r, ResultsFormat::Markdown);
  EXPECT_EQ(md.rfind("| point | stages.cluster.plugin | n | status |", 0), 0u) << md;
  EXPECT_NE(md.find("| 0.6 ± 0.141421 |"), std::string::npos) << md;
  std::string table = format_sweep_results(r, ResultsFormat::Table);
  EXPECT_NE(table.find("0.9 ± 0.1"), std::string::npos) << table;

  // --per-run lists the six runs with their seeds.
  rows = parse_csv(format_sweep_results(r, ResultsFormat::Csv, true));
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[0][column(rows[0], "seed")], "seed");
  EXPECT_EQ(rows[3][column(rows[0], "seed")], "3");
  EXPECT_EQ(rows[3][column(rows[0], "status")], "failed");
  EXPECT_EQ(rows[3][column(rows[0], "cluster.accuracy")], "");  // missing = empty
  EXPECT_EQ(rows[1][column(rows[0], "cluster.extra")], "");
  EXPECT_EQ(rows[4][column(rows[0], "cluster.extra")], "x");
  EXPECT_EQ(rows[3][column(rows[0], "error")], "segment failed, on purpose");
}

TEST(SweepResults, json_round_trips_the_figures_of_results_json) {
  TempDir dir;
  write_repeated_sweep(dir);
  SweepResults r = read_sweep_results(dir.path().string());
  nlohmann::json j = nlohmann::json::parse(format_sweep_results(r, ResultsFormat::Json));
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const auto& run = j["runs"][i];
    EXPECT_EQ(run["run"], r.runs[i].run);
    EXPECT_EQ(run["metrics"], r.runs[i].metrics);
    EXPECT_EQ(run["values"], r.runs[i].values);
    if (r.runs[i].status == "ok") {
      nlohmann::json results = nlohmann::json::parse(cohandle::test::read_file(dir / (r.runs[i].run + "/results.json")));
      EXPECT_EQ(run["metrics"], results["metrics"]);
      EXPECT_EQ(run["seconds"], results["seconds"]);
      EXPECT_EQ(run["stages"]["segment"], results["stages"][1]["seconds"]);
    }
  }
}

TEST(SweepResults, csv_quotes_fields_and_markdown_escapes_bars) {
  TempDir dir;
  write_run(dir, "000-a", 0, 1, {{"k", "a,b \"q\""}}, "ok", {{"m", 1.5}}, 0.5);
  nlohmann::json sweep = {{"name", "q"}, {"keys", {"k"}}, {"repeat", 1},
                          {"runs", {{{"folder", "000-a"}, {"point", 0}, {"values", {{"k", "a,b \"q\""}}}, {"status", "ok"}}}}};
  write_file(dir / "sweep.json", sweep.dump());
  SweepResults r = read_sweep_results(dir.path().string());
  auto rows = parse_csv(format_sweep_results(r, ResultsFormat::Csv));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][1], "a,b \"q\"");
  EXPECT_EQ(rows[1][column(rows[0], "m")], "1.5");
  r.runs[0].values["k"] = "x|y";
  EXPECT_NE(format_sweep_results(r, ResultsFormat::Markdown).find("x\\|y"), std::string::npos);
}

TEST(SweepResults, a_folder_that_is_neither_is_an_input_error) {
  TempDir dir;
  EXPECT_THROW(read_sweep_results(dir.path().string()), InputError);
  write_file(dir / "sweep.json", "{ not json");
  EXPECT_THROW(read_sweep_results(dir.path().string()), InputError);
  EXPECT_THROW(results_format_from_string("xml"), InputError);
  EXPECT_EQ(results_format_from_string("md"), ResultsFormat::Markdown);
}

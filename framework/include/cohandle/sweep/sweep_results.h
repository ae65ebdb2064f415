#pragma once
// sweep_results: the results of a sweep (or of one run) as a table (`cohandle results`).
//
// One row per run: the swept values, the status, every metric of results.json (the union over
// the runs; a run without a metric has an empty cell), the stage timings (`seconds.<stage>`)
// and the total. When the sweep repeated each point over seeds, rows are grouped per point with
// the mean, standard deviation and count of each figure over the point's successful runs.
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"

namespace cohandle {

struct RunResult {
  std::string run;           ///< folder name
  int point = 0;             ///< the sweep point it belongs to
  nlohmann::json values = nlohmann::json::object();  ///< swept key path -> value
  nlohmann::json seed;       ///< the run's seed (null when unknown)
  std::string status;        ///< ok, failed, not-run, pending, running
  std::string error;
  nlohmann::json metrics = nlohmann::json::object();  ///< results.json's metrics (empty without results)
  std::vector<std::pair<std::string, double>> stage_seconds;  ///< results.json's stages, in run order
  nlohmann::json seconds;    ///< results.json's total seconds (null without results)
};

struct SweepResults {
  std::string dir;
  std::string name;
  std::vector<std::string> keys;  ///< swept key paths, in the sweep file's order
  int repeat = 1;
  std::vector<RunResult> runs;
};

enum class ResultsFormat { Table, Csv, Markdown, Json };

/// Mean, sample standard deviation (n - 1 in the denominator; 0 when n < 2) and count.
struct FigureSummary {
  double mean = 0;
  double std = 0;
  int n = 0;
};
COHANDLE_EXPORT FigureSummary summarize(const std::vector<double>& values);

/// Reads a sweep's folder (with sweep.json) or a single run's folder (with results.json).
/// Throws InputError when `dir` is neither, or a file in it is not valid JSON.
COHANDLE_EXPORT SweepResults read_sweep_results(const std::string& dir);

/// The results as text. `per_run` lists every run even when points were repeated.
/// Json: { name, dir, keys, repeat, runs: [...], points: [...] (when repeated) }; Csv has a
/// header row and `<figure>.mean`/`<figure>.std` columns for grouped rows; Markdown and Table
/// print grouped figures as "mean ± std".
COHANDLE_EXPORT std::string format_sweep_results(const SweepResults& results, ResultsFormat format, bool per_run = false);

/// Keeps only the figures (metrics, `seconds.<stage>`, `seconds`) whose name matches one of
/// `patterns`, shell globs such as "cluster.*" or "seconds"; no patterns keeps everything.
COHANDLE_EXPORT void select_figures(SweepResults* results, const std::vector<std::string>& patterns);

/// "table", "csv", "md" (or "markdown"), "json"; throws InputError naming the valid ones.
COHANDLE_EXPORT ResultsFormat results_format_from_string(const std::string& name);

}  // namespace cohandle

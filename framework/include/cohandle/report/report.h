#pragma once
// cohandle report: one self-contained HTML file for a run's or a sweep's folder (docs/report.md).
//
// The page is the browser bundle built from web/ (the 3D viewer and the report's code, with
// three.js and Chart.js inside), inlined, and the folder's data embedded as one JSON block:
// the results table (read_sweep_results), the per-edit timings and plans, the most significant
// conditionals of the learned model, and per edit the model and its handles before and after,
// as base64 float32/uint32 arrays. It opens offline: the page fetches nothing.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"

namespace cohandle {

struct ReportOptions {
  std::string out_file;          ///< empty: <dir>/report.html
  std::string bundle_dir;        ///< folder with cohandle-report.js and cohandle-report.css; empty: find_report_bundle(executable)
  std::string executable;        ///< the cohandle command, whose folder find_report_bundle looks beside
  int top_conditionals = 8;      ///< conditionals drawn, the strongest first (HandleModel::significant)
  int max_views = 8;             ///< deformed edits shown in 3D, in task order, runs in order within a task
  std::size_t max_faces = 60000;  ///< faces per mesh in the page; larger meshes are decimated (a note says so)
};

struct ReportSummary {
  std::string file;   ///< the report written
  std::string kind;   ///< "run" or "sweep"
  int runs = 0;
  int edits = 0;      ///< edit plans found
  int views = 0;      ///< edits shown in 3D
  std::size_t bytes = 0;
  std::vector<std::string> notes;  ///< what the report left out or reduced, and why
};

/// The data the report embeds, read from `dir` (a run's folder with results.json, or a sweep's
/// with sweep.json): { format: 1, kind, title, dir, generated_by, results (what `cohandle results
/// --format json` prints), edits: [...], conditionals: {run, items: [...]} or null, views: [...],
/// notes: [...] }. docs/report.md lists the fields. Throws InputError when `dir` is neither a run
/// nor a sweep, or one of its files cannot be read or parsed (naming the file).
COHANDLE_EXPORT nlohmann::json report_data(const std::string& dir, const ReportOptions& options);

/// The HTML page: `style` and `script` inlined, `data` in a <script type="application/json"
/// id="cohandle-report-data"> block (with "</" written "<\/" so the block cannot end early).
/// Throws InputError when `script` or `style` contains "</script" or "</style", which would end
/// its element early.
COHANDLE_EXPORT std::string report_html(const nlohmann::json& data, const std::string& script, const std::string& style);

/// The embedded data back from a page report_html wrote; throws InputError when there is no
/// data block or it is not JSON.
COHANDLE_EXPORT nlohmann::json report_data_from_html(const std::string& html);

/// Reads `dir`, then the bundle, and writes the report to options.out_file (default
/// <dir>/report.html) under a temporary name renamed at the end, so no partial report is left.
/// Throws InputError as report_data does, when the bundle is missing (from options.bundle_dir, or
/// wherever find_report_bundle looks), or the file cannot be written.
COHANDLE_EXPORT ReportSummary write_report(const std::string& dir, const ReportOptions& options);

/// The folder holding the report bundle: the first of `COHANDLE_WEB_DIR`, <exe dir>/../share/cohandle/web
/// (the build tree and an installed tree alike) and the configured install folder that has
/// cohandle-report.js. Throws InputError naming the places looked in and how to build the bundle.
COHANDLE_EXPORT std::string find_report_bundle(const std::string& executable);

}  // namespace cohandle

#include "cohandle/pipeline/diagnostics.h"

#include <algorithm>

namespace cohandle {

std::string format_diagnostic(const Diagnostic& d) {
  std::string text = format_location(d.where) + "error: ";
  if (!d.key_path.empty()) text += d.key_path + ": ";
  text += d.message;
  if (!d.source_line.empty()) {
    text += "\n  " + d.source_line + "\n  ";
    // The caret lines up under the column; tabs are kept so it lines up in a terminal too.
    for (int i = 1; i < d.where.column && i <= static_cast<int>(d.source_line.size()); ++i) {
      text += d.source_line[i - 1] == '\t' ? '\t' : ' ';
    }
    text += "^";
  }
  return text;
}

namespace {

std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (const Diagnostic& d : diagnostics) {
    if (!text.empty()) text += "\n";
    text += format_diagnostic(d);
  }
  return text;
}

SourceLocation first_location(const std::vector<Diagnostic>& diagnostics) {
  return diagnostics.empty() ? SourceLocation{} : diagnostics.front().where;
}

// File order reads best: problems in the file by line and column, then those in --set values.
std::vector<Diagnostic> in_file_order(std::vector<Diagnostic> diagnostics) {
  std::stable_sort(diagnostics.begin(), diagnostics.end(), [](const Diagnostic& a, const Diagnostic& b) {
    bool a_in_file = a.where.line > 0, b_in_file = b.where.line > 0;
    if (a_in_file != b_in_file) return a_in_file;
    if (a.where.line != b.where.line) return a.where.line < b.where.line;
    return a.where.column < b.where.column;
  });
  return diagnostics;
}

}  // namespace

PipelineError::PipelineError(std::vector<Diagnostic> diagnostics_in)
    : PipelineError(in_file_order(std::move(diagnostics_in)), 0) {}

PipelineError::PipelineError(std::vector<Diagnostic> diagnostics, int)
    : InputError(Preformatted{}, join_diagnostics(diagnostics), first_location(diagnostics)), diagnostics_(std::move(diagnostics)) {}
PipelineError::~PipelineError() = default;

}  // namespace cohandle

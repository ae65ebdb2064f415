#include "cohandle/pipeline/diagnostics.h"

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

}  // namespace

PipelineError::PipelineError(std::vector<Diagnostic> diagnostics)
    : InputError(Preformatted{}, join_diagnostics(diagnostics), first_location(diagnostics)), diagnostics_(std::move(diagnostics)) {}
PipelineError::~PipelineError() = default;

}  // namespace cohandle

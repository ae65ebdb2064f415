#pragma once
// Diagnostics: errors that point into a pipeline file.
#include <string>
#include <vector>

#include "cohandle/error.h"

namespace cohandle {

/// One problem in a pipeline. Printed as
///   FILE:LINE:COL: error: key.path: message
///     <the offending line>
///     ^
struct Diagnostic {
  SourceLocation where;
  std::string key_path;
  std::string message;
  std::string source_line;  ///< the offending line's text, empty when unknown (e.g. a --set value)
};

COHANDLE_EXPORT std::string format_diagnostic(const Diagnostic& d);

/// All the problems found in one pipeline; what() is every diagnostic, formatted, one after
/// another. An InputError, so the command exits with code 2.
class COHANDLE_EXPORT PipelineError : public InputError {
 public:
  /// Diagnostics are kept in file order (line, column), those from --set values last.
  explicit PipelineError(std::vector<Diagnostic> diagnostics);
  ~PipelineError() override;
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  PipelineError(std::vector<Diagnostic> sorted, int);
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace cohandle

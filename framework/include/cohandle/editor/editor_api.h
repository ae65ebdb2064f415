#pragma once
// EditorApi: the interactive editor's requests and answers, without a socket (docs/editor.md,
// "API"). EditorServer puts it on HTTP; tests call handle() directly.
//
// Every answer of /api/ is JSON; errors are {"error": {"status", "message"}} with a 4xx status
// for anything the client got wrong, and such a request changes nothing. Clients are kept apart
// by sessions: POST /api/session returns a random token, which every other call carries, and
// each session has its own EditorSession. Request bodies and each session's request rate are
// bounded; the page's files are a fixed set read once at start, and no path a client sends is
// ever opened.
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "cohandle/editor/editor_model.h"
#include "cohandle/export.h"

namespace cohandle {

struct EditorApiOptions {
  /// Largest request body accepted, in bytes; larger ones get 413. >= 1024.
  std::size_t max_body_bytes = 1 << 20;
  /// Sessions kept at once; a new one beyond it replaces the one unused longest if that one has
  /// been idle for `idle_seconds`, else gets 503. >= 1.
  int max_sessions = 32;
  /// Seconds after which an unused session may be replaced; >= 0.
  double idle_seconds = 600.0;
  /// Per session (and for session creation, over all clients): requests per second on average
  /// (> 0) and in a burst (>= 1); beyond them 429. A drag sends one request per answer, so a
  /// page stays well below the default.
  double rate_per_second = 200.0;
  double rate_burst = 400.0;
  /// The clock the rate bound and idleness use, in seconds; empty: std::chrono::steady_clock.
  std::function<double()> clock;

  /// False with a message naming the option, its value and the bound when one is out of range.
  COHANDLE_EXPORT bool is_valid(std::string* why) const;
};

struct ApiRequest {
  std::string method;  ///< "GET", "POST", ...
  std::string path;    ///< without the query string, e.g. "/api/edit"
  std::string body;
};

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::string filename;  ///< for downloads (export): the name the browser saves it under
};

/// One file of the page, served at a fixed path.
struct StaticFile {
  std::string content_type;
  std::string body;
};

class COHANDLE_EXPORT EditorApi {
 public:
  /// `files`: URL path ("/", "/cohandle-editor.js", ...) -> content. Throws InputError when
  /// `options` is not valid.
  EditorApi(std::shared_ptr<const EditorModel> model, std::map<std::string, StaticFile> files,
            EditorApiOptions options = {});
  ~EditorApi();

  /// Answers one request; thread-safe (requests of one session run one at a time, those of
  /// different sessions concurrently). Never throws: internal failures become a 500 answer.
  ApiResponse handle(const ApiRequest& request);

  /// Sessions alive now.
  std::size_t session_count() const;

  struct Session;  // one client's state, its lock and its rate bucket

 private:
  ApiResponse route(const ApiRequest& request);
  std::shared_ptr<Session> find_session(const std::string& token);
  ApiResponse create_session();
  double now() const;

  std::shared_ptr<const EditorModel> model_;
  std::map<std::string, StaticFile> files_;
  EditorApiOptions options_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  double creation_tokens_ = 0.0;
  double creation_time_ = 0.0;
};

/// The page's files from the bundle folder (find_report_bundle: editor.html, cohandle-editor.js,
/// cohandle-editor.css), keyed by the URL path each is served at. Throws InputError naming the
/// folder and the missing file.
COHANDLE_EXPORT std::map<std::string, StaticFile> editor_page_files(const std::string& bundle_dir);

}  // namespace cohandle

#pragma once
// EditorServer: EditorApi on HTTP (cpp-httplib, Debian's libcpp-httplib): JSON over POST with
// keep-alive, loopback by default (docs/editor.md).
#include <memory>
#include <string>

#include "cohandle/editor/editor_api.h"
#include "cohandle/export.h"

namespace cohandle {

struct EditorServerOptions {
  std::string host = "127.0.0.1";  ///< address to listen on (an IPv4 or IPv6 literal, or "localhost")
  int port = 8080;                 ///< 0: pick a free port (port() says which); 0..65535
  std::size_t max_body_bytes = 1 << 20;  ///< bodies above it are refused with 413 before they are read in full
  /// Requests served at once (each kept-alive connection holds one while it is open); >= 1.
  int threads = 16;
  /// Seconds an idle kept-alive connection stays open; >= 1.
  int keep_alive_seconds = 10;
};

class COHANDLE_EXPORT EditorServer {
 public:
  /// Binds the socket (not yet serving). Throws InputError naming the address when it cannot
  /// be bound (in use, not an address of this machine, port out of range), or for threads or
  /// keep_alive_seconds below 1. `api` must outlive
  /// the server.
  EditorServer(EditorApi& api, const EditorServerOptions& options);
  ~EditorServer();

  /// The bound port.
  int port() const { return port_; }
  /// Serves until stop() is called (from another thread or a signal handler's thread).
  void run();
  /// Ends run(); safe to call from any thread, more than once.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

/// True when `host` is a loopback address (127.0.0.0/8, ::1, localhost).
COHANDLE_EXPORT bool is_loopback_host(const std::string& host);

}  // namespace cohandle

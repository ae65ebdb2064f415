#include "cohandle/editor/editor_server.h"

#include <httplib.h>

#include "cohandle/error.h"

namespace cohandle {

struct EditorServer::Impl {
  httplib::Server server;
};

namespace {

void answer(const ApiResponse& a, httplib::Response& res) {
  res.status = a.status;
  res.set_content(a.body, a.content_type);
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Content-Type-Options", "nosniff");
  if (!a.filename.empty()) res.set_header("Content-Disposition", "attachment; filename=\"" + a.filename + "\"");
}

void refuse(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(nlohmann::json({{"error", {{"status", status}, {"message", message}}}}).dump(), "application/json");
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

EditorServer::EditorServer(EditorApi& api, const EditorServerOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.port < 0 || options.port > 65535) {
    throw InputError("--port " + std::to_string(options.port) + " is outside 0..65535 (0: pick a free port)");
  }
  if (options.threads < 1 || options.keep_alive_seconds < 1) {
    throw InputError("editor server: threads (" + std::to_string(options.threads) + ") and keep_alive_seconds (" +
                     std::to_string(options.keep_alive_seconds) + ") must be >= 1");
  }
  httplib::Server& s = impl_->server;
  const auto threads = static_cast<std::size_t>(options.threads);
  s.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  s.set_payload_max_length(options.max_body_bytes);
  // Each drag step is one small request answered at once: Nagle's delay would add tens of ms.
  s.set_tcp_nodelay(true);
  s.set_keep_alive_max_count(100000);
  s.set_keep_alive_timeout(options.keep_alive_seconds);
  // Before any route: on loopback, a Host header other than the loopback names is a page of
  // another site reaching this port through DNS rebinding (403); and API calls must say they
  // send JSON, which a page of another site cannot do without the CORS preflight this server
  // never grants (415).
  const bool loopback = is_loopback_host(options.host);
  s.set_pre_routing_handler([loopback](const httplib::Request& req, httplib::Response& res) {
    if (loopback) {
      std::string host = req.get_header_value("Host");
      const std::size_t colon = host.rfind(':');
      if (colon != std::string::npos && host.find(']', colon) == std::string::npos) host = host.substr(0, colon);
      if (host != "127.0.0.1" && host != "localhost" && host != "[::1]" && host.rfind("127.", 0) != 0) {
        refuse(res, 403, "this editor answers only requests addressed to a loopback name (127.0.0.1, localhost)");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    if (req.method == "POST" && req.path.rfind("/api/", 0) == 0 &&
        req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
      refuse(res, 415, "API calls take a JSON body: send Content-Type: application/json");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  auto handler = [&api](const httplib::Request& req, httplib::Response& res) {
    answer(api.handle({req.method, req.path, req.body}), res);
  };
  s.Get(".*", handler);
  s.Post(".*", handler);
  // Anything httplib refuses itself (a body over the limit: 413, unknown methods, bad requests)
  // is answered in the API's JSON form too.
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string message = res.status == 413 ? "the request body is larger than the limit"
                                                  : "the request was refused (HTTP " + std::to_string(res.status) + ")";
    res.set_content(nlohmann::json({{"error", {{"status", res.status}, {"message", message}}}}).dump(),
                    "application/json");
  });
  const std::string host = options.host == "localhost" ? "127.0.0.1" : options.host;
  if (options.port == 0) {
    port_ = s.bind_to_any_port(host);
  } else {
    port_ = s.bind_to_port(host, options.port) ? options.port : -1;
  }
  if (port_ <= 0) {
    throw InputError("cannot listen on " + options.host + ":" + std::to_string(options.port) +
                     " (in use, or not an address of this machine); choose another --port or --host");
  }
}

EditorServer::~EditorServer() { stop(); }

void EditorServer::run() { impl_->server.listen_after_bind(); }

void EditorServer::stop() { impl_->server.stop(); }

}  // namespace cohandle

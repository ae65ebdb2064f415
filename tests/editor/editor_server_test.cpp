// EditorServer: the API on HTTP (cpp-httplib) on loopback: keep-alive round trips, bodies above
// the limit refused with JSON, several clients at once each in their own session.
#include "cohandle/editor/editor_server.h"

#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <httplib.h>

#include "cohandle/propagate/handle_configuration.h"
#include "editor_fixture.h"

namespace cohandle {
namespace {

using test::editor_model;
using test::find_dof;

// A server on a free loopback port, serving on a thread of its own.
struct RunningServer {
  EditorApi api;
  EditorServer server;
  std::thread thread;
  explicit RunningServer(EditorServerOptions options = {})
      : api(editor_model(), {{"/", {"text/html", "<p>editor</p>"}}}),
        server(api, [&] {
          options.port = 0;
          return options;
        }()),
        thread([this] { server.run(); }) {}
  ~RunningServer() {
    server.stop();
    thread.join();
  }
};

nlohmann::json post(httplib::Client& c, const std::string& path, const nlohmann::json& body, int* status = nullptr) {
  auto r = c.Post(path.c_str(), body.dump(), "application/json");
  EXPECT_TRUE(r) << "no answer from " << path;
  if (!r) return {};
  if (status) *status = r->status;
  return nlohmann::json::parse(r->body);
}

TEST(EditorServer, serves_the_page_and_the_api_on_loopback) {
  RunningServer s;
  ASSERT_GT(s.server.port(), 0);
  httplib::Client c("127.0.0.1", s.server.port());
  c.set_keep_alive(true);
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->body, "<p>editor</p>");
  auto missing = c.Get("/../etc/passwd");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(missing->get_header_value("Content-Type"), "application/json");
  int status = 0;
  const std::string session = post(c, "/api/session", nlohmann::json::object(), &status).at("session");
  EXPECT_EQ(status, 200);
  const nlohmann::json opened = post(c, "/api/open", {{"session", session}, {"shape", 0}}, &status);
  EXPECT_EQ(status, 200);
  EXPECT_EQ(opened.at("vertices"), editor_model()->analysis.collection.shapes[0].mesh.V.rows());
  // Many requests over the one kept-alive connection.
  for (int i = 0; i < 20; ++i) {
    post(c, "/api/state", {{"session", session}}, &status);
    EXPECT_EQ(status, 200);
  }
}

TEST(EditorServer, a_body_above_the_limit_gets_413_json) {
  EditorServerOptions options;
  options.max_body_bytes = 2048;
  RunningServer s(options);
  httplib::Client c("127.0.0.1", s.server.port());
  auto r = c.Post("/api/state", std::string(1 << 20, 'x'), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  const nlohmann::json j = nlohmann::json::parse(r->body);
  EXPECT_EQ(j.at("error").at("status"), 413);
}

TEST(EditorServer, refuses_other_sites_pages) {
  RunningServer s;
  httplib::Client c("127.0.0.1", s.server.port());
  // DNS rebinding: a page of another site reaching the loopback port under its own name.
  auto rebound = c.Post("/api/session", httplib::Headers{{"Host", "evil.example:8080"}}, "{}", "application/json");
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  EXPECT_EQ(nlohmann::json::parse(rebound->body).at("error").at("status"), 403);
  // A cross-site form or fetch without preflight can send text/plain only.
  auto plain = c.Post("/api/session", "{}", "text/plain");
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->status, 415);
  EXPECT_EQ(s.api.session_count(), 0u);
  auto named = c.Post("/api/session", httplib::Headers{{"Host", "localhost:" + std::to_string(s.server.port())}}, "{}",
                      "application/json");
  ASSERT_TRUE(named);
  EXPECT_EQ(named->status, 200);
}

TEST(EditorServer, clients_at_once_do_not_interfere) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  ASSERT_GE(handle, 0);
  const double v = handle_configuration(model->analysis.model, 0)[static_cast<std::size_t>(handle)].at(dof);
  RunningServer s;
  constexpr int kClients = 3;
  // Client k sets the DOF k steps away; each must see its own answer, the one a lone client gets.
  std::vector<std::string> seen(kClients), alone(kClients);
  auto run_client = [&](int k, std::vector<std::string>& out) {
    httplib::Client c("127.0.0.1", s.server.port());
    c.set_keep_alive(true);
    const std::string session = post(c, "/api/session", nlohmann::json::object()).at("session");
    post(c, "/api/open", {{"session", session}, {"shape", 0}});
    nlohmann::json last;
    for (int step = 1; step <= 3; ++step) {
      const double value = v * (1.0 + 0.03 * (k + 1) * step / 3.0) + 0.003 * (k + 1) * step;
      last = post(c, "/api/edit", {{"session", session}, {"handle", handle}, {"values", {{to_string(dof), value}}},
                                   {"new_step", step == 1}});
    }
    out[static_cast<std::size_t>(k)] = last.value("positions", std::string());
  };
  for (int k = 0; k < kClients; ++k) run_client(k, alone);
  std::vector<std::thread> threads;
  for (int k = 0; k < kClients; ++k) threads.emplace_back(run_client, k, std::ref(seen));
  for (auto& t : threads) t.join();
  for (int k = 0; k < kClients; ++k) {
    EXPECT_FALSE(seen[static_cast<std::size_t>(k)].empty());
    EXPECT_EQ(seen[static_cast<std::size_t>(k)], alone[static_cast<std::size_t>(k)]) << "client " << k;
  }
  EXPECT_NE(seen[0], seen[1]);
}

TEST(EditorServer, refuses_an_address_it_cannot_bind) {
  EditorApi api(editor_model(), {});
  EditorServerOptions options;
  options.host = "203.0.113.7";  // TEST-NET-3: not an address of this machine
  options.port = 0;
  EXPECT_THROW(EditorServer(api, options), InputError);
  options.host = "127.0.0.1";
  options.port = 70000;
  EXPECT_THROW(EditorServer(api, options), InputError);
  options.port = 0;
  options.threads = 0;
  EXPECT_THROW(EditorServer(api, options), InputError);
}

TEST(EditorServer, knows_loopback_addresses) {
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("127.1.2.3"));
  EXPECT_TRUE(is_loopback_host("::1"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(is_loopback_host("192.168.1.4"));
}

}  // namespace
}  // namespace cohandle

// EditorApi without a socket: sessions by token, JSON errors that change nothing, the bounds on
// bodies, rates and sessions, the page's fixed files.
#include "cohandle/editor/editor_api.h"

#include <gtest/gtest.h>

#include "cohandle/propagate/handle_configuration.h"
#include "editor_fixture.h"

namespace cohandle {
namespace {

using test::editor_model;
using test::find_dof;

std::map<std::string, StaticFile> page() { return {{"/", {"text/html", "<!doctype html><p>editor</p>"}}}; }

nlohmann::json json_of(const ApiResponse& r) { return nlohmann::json::parse(r.body); }

ApiResponse post(EditorApi& api, const std::string& path, const nlohmann::json& body) {
  return api.handle({"POST", path, body.dump()});
}

std::string new_session(EditorApi& api) {
  const ApiResponse r = api.handle({"POST", "/api/session", ""});
  EXPECT_EQ(r.status, 200) << r.body;
  return json_of(r).at("session").get<std::string>();
}

std::string positions(EditorApi& api, const std::string& session) {
  const ApiResponse r = post(api, "/api/state", {{"session", session}});
  EXPECT_EQ(r.status, 200) << r.body;
  return json_of(r).at("positions").get<std::string>();
}

void expect_error(const ApiResponse& r, int status) {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_EQ(r.content_type, "application/json");
  const nlohmann::json j = json_of(r);
  EXPECT_EQ(j.at("error").at("status"), status);
  EXPECT_FALSE(j.at("error").at("message").get<std::string>().empty());
}

TEST(EditorApi, sessions_have_random_tokens_and_the_collection) {
  EditorApi api(editor_model(), page());
  const ApiResponse r = api.handle({"POST", "/api/session", ""});
  ASSERT_EQ(r.status, 200);
  const nlohmann::json j = json_of(r);
  const std::string a = j.at("session"), b = new_session(api);
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
  EXPECT_EQ(j.at("shapes").size(), editor_model()->shape_ids.size());
  EXPECT_EQ(j.at("deform"), "influence");
  EXPECT_EQ(api.session_count(), 2u);
}

TEST(EditorApi, an_edit_round_trip_and_undo) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  ASSERT_GE(handle, 0);
  EditorApi api(model, page());
  const std::string s = new_session(api);
  const ApiResponse opened = post(api, "/api/open", {{"session", s}, {"shape", 0}});
  ASSERT_EQ(opened.status, 200) << opened.body;
  const nlohmann::json o = json_of(opened);
  EXPECT_FALSE(o.at("model").at("handles").empty());
  const std::string original = o.at("positions");
  const double v = handle_configuration(model->analysis.model, 0)[static_cast<std::size_t>(handle)].at(dof);
  const ApiResponse edited =
      post(api, "/api/edit", {{"session", s}, {"handle", handle}, {"values", {{to_string(dof), v * 1.1 + 0.01}}}});
  ASSERT_EQ(edited.status, 200) << edited.body;
  const nlohmann::json e = json_of(edited);
  EXPECT_NE(e.at("positions"), original);
  EXPECT_TRUE(e.at("can_undo").get<bool>());
  EXPECT_GE(e.at("seconds").at("server").get<double>(), e.at("seconds").at("total").get<double>());
  EXPECT_FALSE(e.at("targets").empty());
  EXPECT_EQ(e.at("targets")[0].at("matrix").size(), 16u);
  const ApiResponse undone = post(api, "/api/undo", {{"session", s}});
  ASSERT_EQ(undone.status, 200);
  EXPECT_EQ(json_of(undone).at("positions"), original);
  expect_error(post(api, "/api/undo", {{"session", s}}), 409);
}

TEST(EditorApi, malformed_and_out_of_range_requests_get_4xx_json_and_change_nothing) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  const auto [fixed_handle, fixed_dof] = find_dof(*model, "fixed");
  ASSERT_GE(handle, 0);
  ASSERT_GE(fixed_handle, 0);
  EditorApi api(model, page());
  const std::string s = new_session(api);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", handle}, {"values", {{"r", 0.1}}}}), 409);  // nothing open
  ASSERT_EQ(post(api, "/api/open", {{"session", s}, {"shape", 0}}).status, 200);
  const std::string before = positions(api, s);
  const std::string d = to_string(dof);
  expect_error(api.handle({"POST", "/api/edit", "{not json"}), 400);
  expect_error(api.handle({"POST", "/api/edit", "[1, 2]"}), 400);
  expect_error(post(api, "/api/edit", {{"handle", handle}, {"values", {{d, 0.1}}}}), 400);  // no session
  expect_error(post(api, "/api/edit", {{"session", "0123"}, {"handle", handle}, {"values", {{d, 0.1}}}}), 404);
  expect_error(post(api, "/api/edit", {{"session", s}, {"values", {{d, 0.1}}}}), 400);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", "one"}, {"values", {{d, 0.1}}}}), 400);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", handle}, {"values", {{"warp", 0.1}}}}), 400);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", handle}, {"values", {{d, "big"}}}}), 400);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", handle}, {"values", {{d, 1e300}}}}), 400);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", handle}, {"values", nlohmann::json::object()}}), 400);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", handle}, {"values", {{d, 0.1}}}, {"new_step", 3}}), 400);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", 100000}, {"values", {{d, 0.1}}}}), 422);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", -5}, {"values", {{d, 0.1}}}}), 422);
  expect_error(post(api, "/api/edit", {{"session", s}, {"handle", fixed_handle}, {"values", {{to_string(fixed_dof), 123.0}}}}), 422);
  expect_error(post(api, "/api/open", {{"session", s}, {"shape", 1000}}), 422);
  expect_error(post(api, "/api/constraints", {{"session", s}, {"mode", "sideways"}}), 400);
  expect_error(post(api, "/api/export", {{"session", s}, {"format", "../../etc/passwd"}}), 400);
  expect_error(api.handle({"GET", "/api/edit", ""}), 405);
  expect_error(api.handle({"POST", "/api/nothing", "{}"}), 404);
  EXPECT_EQ(positions(api, s), before);
  const nlohmann::json state = json_of(post(api, "/api/state", {{"session", s}}));
  EXPECT_FALSE(state.at("can_undo").get<bool>());
  EXPECT_EQ(state.at("shape"), 0);
}

TEST(EditorApi, bodies_above_the_limit_get_413) {
  EditorApiOptions options;
  options.max_body_bytes = 4096;
  EditorApi api(editor_model(), page(), options);
  const std::string s = new_session(api);
  const std::string big = nlohmann::json({{"session", s}, {"pad", std::string(5000, 'x')}}).dump();
  expect_error(api.handle({"POST", "/api/state", big}), 413);
}

TEST(EditorApi, each_session_is_rate_bounded) {
  double now = 100.0;
  EditorApiOptions options;
  options.clock = [&now] { return now; };
  options.rate_burst = 3;
  options.rate_per_second = 1;
  EditorApi api(editor_model(), page(), options);
  const std::string a = new_session(api), b = new_session(api);
  ASSERT_EQ(post(api, "/api/open", {{"session", a}, {"shape", 0}}).status, 200);
  EXPECT_EQ(post(api, "/api/state", {{"session", a}}).status, 200);
  EXPECT_EQ(post(api, "/api/state", {{"session", a}}).status, 200);
  expect_error(post(api, "/api/state", {{"session", a}}), 429);
  // The other session has its own bound.
  EXPECT_EQ(post(api, "/api/open", {{"session", b}, {"shape", 0}}).status, 200);
  now += 1.0;
  EXPECT_EQ(post(api, "/api/state", {{"session", a}}).status, 200);
  expect_error(post(api, "/api/state", {{"session", a}}), 429);
  // New sessions are bounded too: a and b used two of the burst of 3, a second gave one back.
  new_session(api);
  new_session(api);
  expect_error(api.handle({"POST", "/api/session", ""}), 429);
}

TEST(EditorApi, sessions_beyond_the_limit_replace_only_idle_ones) {
  double now = 0.0;
  EditorApiOptions options;
  options.clock = [&now] { return now; };
  options.max_sessions = 1;
  options.idle_seconds = 60;
  EditorApi api(editor_model(), page(), options);
  const std::string a = new_session(api);
  expect_error(api.handle({"POST", "/api/session", ""}), 503);
  now += 61;
  const std::string b = new_session(api);
  EXPECT_NE(a, b);
  expect_error(post(api, "/api/state", {{"session", a}}), 404);
  EXPECT_EQ(api.session_count(), 1u);
}

TEST(EditorApi, the_page_is_a_fixed_set_of_files) {
  EditorApi api(editor_model(), page());
  const ApiResponse r = api.handle({"GET", "/", ""});
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "text/html");
  for (const std::string path : {"/../../etc/passwd", "/etc/passwd", "/CMakeLists.txt", "//", "/index.html"}) {
    expect_error(api.handle({"GET", path, ""}), 404);
  }
  expect_error(api.handle({"POST", "/", ""}), 405);
  const nlohmann::json semantic = json_of(api.handle({"GET", "/api/semantic", ""}));
  EXPECT_TRUE(semantic.at("parameters").is_array());
}

TEST(EditorApi, semantic_parameters_name_their_handles) {
  auto model = std::make_shared<EditorModel>(*editor_model());
  const std::string wheel = model->analysis.model.handles.front().name;
  model->semantic = nlohmann::json::array({{{"name", "first"}, {"handle", wheel}, {"dof", "r"}},
                                           {{"name", "nothing"}, {"handle", "no-such-handle"}, {"dof", "r"}}});
  EditorApi api(model, page());
  const nlohmann::json j = json_of(api.handle({"GET", "/api/semantic", ""}));
  ASSERT_EQ(j.at("parameters").size(), 2u);
  EXPECT_EQ(j.at("parameters")[0].at("name"), "first");
  EXPECT_FALSE(j.at("parameters")[0].at("handles").empty());
  EXPECT_EQ(j.at("parameters")[0].at("handles")[0], 0);
  EXPECT_TRUE(j.at("parameters")[1].at("handles").empty());
}

TEST(EditorApi, the_pipelines_semantic_parameters_are_served) {
  EditorApi api(editor_model(), page());
  const nlohmann::json j = json_of(api.handle({"GET", "/api/semantic", ""}));
  ASSERT_EQ(j.at("parameters").size(), 1u);
  const nlohmann::json& p = j.at("parameters")[0];
  EXPECT_EQ(p.at("name"), "front-wheel.radius");
  EXPECT_EQ(p.at("handle"), "wheel-front-left:radial");
  EXPECT_EQ(p.at("dof"), "r");
  ASSERT_EQ(p.at("handles").size(), 1u);
  EXPECT_EQ(editor_model()->analysis.model.handles.at(p.at("handles")[0].get<std::size_t>()).name, "wheel-front-left:radial");
}

TEST(EditorApi, export_gives_the_deformed_model_as_obj_and_glb) {
  EditorApi api(editor_model(), page());
  const std::string s = new_session(api);
  ASSERT_EQ(post(api, "/api/open", {{"session", s}, {"shape", 0}}).status, 200);
  const ApiResponse obj = post(api, "/api/export", {{"session", s}, {"format", "obj"}});
  ASSERT_EQ(obj.status, 200);
  EXPECT_EQ(obj.content_type, "model/obj");
  EXPECT_NE(obj.body.find("\nv "), std::string::npos);
  EXPECT_NE(obj.body.find("\nf "), std::string::npos);
  EXPECT_EQ(obj.filename, editor_model()->shape_ids[0] + "-edited.obj");
  const ApiResponse glb = post(api, "/api/export", {{"session", s}, {"format", "glb"}});
  ASSERT_EQ(glb.status, 200);
  EXPECT_EQ(glb.body.substr(0, 4), "glTF");
}

TEST(EditorApi, co_deformation_lists_every_other_model) {
  EditorApi api(editor_model(), page());
  const std::string s = new_session(api);
  ASSERT_EQ(post(api, "/api/open", {{"session", s}, {"shape", 0}}).status, 200);
  const ApiResponse r = post(api, "/api/codeform", {{"session", s}});
  ASSERT_EQ(r.status, 200) << r.body;
  const nlohmann::json j = json_of(r);
  EXPECT_EQ(j.at("models").size(), editor_model()->shape_ids.size() - 1);
  for (const auto& m : j.at("models")) EXPECT_FALSE(m.at("deformed").get<bool>());  // no edit yet
}

TEST(EditorApiOptions, is_valid_names_the_option) {
  EditorApiOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.rate_per_second = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("rate_per_second"), std::string::npos);
  o = {};
  o.max_body_bytes = 10;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("max_body_bytes"), std::string::npos);
  EXPECT_THROW(EditorApi(editor_model(), page(), o), InputError);
}

}  // namespace
}  // namespace cohandle

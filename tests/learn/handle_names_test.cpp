// Every learned handle has a name of its own, so that a task or the editor can address it: when
// the clusterer splits one part's surface into two clusters, the second is "<name>#2".
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/model/handle_model.h"
#include "support/test_support.h"

namespace {

using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

std::string cars_pipeline(const std::string& tasks) {
  std::ifstream in(std::string(COHANDLE_SOURCE_DIR) + "/pipelines/yk14-cars.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("output:"), 0, "  propagate: { plugin: lp }\n");
  return text + tasks;
}

const nlohmann::json& by_name_of(const nlohmann::json& model, const std::string& name) {
  for (const auto& h : model.at("handles")) {
    if (h.at("name") == name) return h;
  }
  throw std::runtime_error("no handle " + name);
}

TEST(HandleNames, split_clusters_of_one_surface_get_numbered_names_that_tasks_address) {
  TempDir dir;
  write_file(dir / "p.yaml", cars_pipeline(""));
  auto r = run_cohandle("run p.yaml --quiet --cache cache --out out", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json model = nlohmann::json::parse(read_file(dir / "out/handles.json"));
  std::map<std::string, const nlohmann::json*> by_name;
  for (const auto& h : model.at("handles")) {
    EXPECT_TRUE(by_name.emplace(h.at("name").get<std::string>(), &h).second) << "two handles named " << h.at("name");
  }
  // The first cars split the spoiler's surfaces; each numbered handle has a plain sibling with at
  // least as many instances. One of them, with a free DOF, on a model its sibling is not on, is
  // edited below.
  std::string name, plain, shape, dof;
  int numbered = 0;
  for (const auto& [candidate, h] : by_name) {
    const std::string base = cohandle::numbered_handle_base(candidate);
    if (base.empty()) continue;
    ++numbered;
    ASSERT_TRUE(by_name.count(base)) << candidate << " has no sibling " << base;
    EXPECT_GE(by_name.at(base)->at("instances").size(), h->at("instances").size()) << candidate;
    if (!name.empty()) continue;
    std::set<std::string> base_shapes;
    for (const auto& inst : by_name.at(base)->at("instances")) base_shapes.insert(inst.at("shape_id").get<std::string>());
    std::string own_shape, free_dof;
    for (const auto& inst : h->at("instances")) {
      if (!base_shapes.count(inst.at("shape_id").get<std::string>())) own_shape = inst.at("shape_id").get<std::string>();
    }
    for (const auto& d : h->at("dofs")) {
      if (d.at("state") != "fixed" && free_dof.empty()) free_dof = d.at("dof").get<std::string>();
    }
    if (own_shape.empty() || free_dof.empty()) continue;
    name = candidate;
    plain = base;
    shape = own_shape;
    dof = free_dof;
  }
  ASSERT_GT(numbered, 0) << "no split cluster on the first cars: nothing to test";
  ASSERT_FALSE(name.empty()) << "no numbered handle with a free DOF on a model of its own";

  // The plain name on a model whose surface is in the numbered handle edits that one, and the
  // plan says so.
  write_file(dir / "plain.yaml",
             cars_pipeline("tasks:\n  - edit: { shape: " + shape + ", handle: \"" + plain + "\", set: { " + dof +
                           ": \"+5%\" } }\n"));
  r = run_cohandle("run plain.yaml --quiet --cache cache --out plain", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto user_edited = [](const nlohmann::json& plan) {
    std::vector<std::string> names;
    for (const auto& h : plan.at("handles")) {
      if (h.at("role") == "user-edited") names.push_back(h.at("name").get<std::string>());
    }
    return names;
  };
  const nlohmann::json by_plain = nlohmann::json::parse(read_file(dir / ("plain/edits/0-" + shape + "/edit_plan.json")));
  EXPECT_EQ(user_edited(by_plain), std::vector<std::string>{name}) << by_plain.at("handles").dump(1);
  bool noted = false;
  for (const auto& note : by_plain.at("notes")) {
    noted = noted || note.get<std::string>().find("its surface there is in '" + name + "'") != std::string::npos;
  }
  EXPECT_TRUE(noted) << by_plain.at("notes").dump(1);
  // The numbered name edits it the same way, without the note.
  write_file(dir / "numbered.yaml",
             cars_pipeline("tasks:\n  - edit: { shape: " + shape + ", handle: \"" + name + "\", set: { " + dof +
                           ": \"+5%\" } }\n"));
  r = run_cohandle("run numbered.yaml --quiet --cache cache --out numbered", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json by_numbered = nlohmann::json::parse(read_file(dir / ("numbered/edits/0-" + shape + "/edit_plan.json")));
  EXPECT_EQ(user_edited(by_numbered), std::vector<std::string>{name});
  EXPECT_EQ(by_numbered.at("user_values"), by_plain.at("user_values"));
  // A semantic parameter bound to the plain name reaches it the same way.
  write_file(dir / "semantic.yaml", cars_pipeline("semantic:\n  part.size: \"" + plain + " " + dof +
                                                  "\"\ntasks:\n  - semantic: { shape: " + shape +
                                                  ", set: { part.size: \"+5%\" } }\n"));
  r = run_cohandle("run semantic.yaml --quiet --cache cache --out semantic", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json by_semantic =
      nlohmann::json::parse(read_file(dir / ("semantic/edits/0-" + shape + "/edit_plan.json")));
  EXPECT_EQ(user_edited(by_semantic), std::vector<std::string>{name}) << by_semantic.at("handles").dump(1);
  // A plain name that is on the model edits its own handle, never a sibling (ranges: its tx may
  // be fixed).
  std::string own_shape;
  for (const auto& inst : by_name_of(model, plain).at("instances")) own_shape = inst.at("shape_id").get<std::string>();
  write_file(dir / "own.yaml",
             cars_pipeline("tasks:\n  - edit: { shape: " + own_shape + ", handle: \"" + plain + "\", set: { tx: \"+0.01\" } }\n"));
  r = run_cohandle("run own.yaml --quiet --cache cache --out own --set stages.propagation.constraints=ranges", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json own = nlohmann::json::parse(read_file(dir / ("own/edits/0-" + own_shape + "/edit_plan.json")));
  EXPECT_EQ(user_edited(own), std::vector<std::string>{plain});
}

}  // namespace

// `cohandle serve` refuses what it cannot serve before it listens: exit 2 with the reason.
#include <gtest/gtest.h>

#include "editor_fixture.h"

namespace cohandle {
namespace {

TEST(ServeCommand, needs_a_deform_stage) {
  test::TempDir dir;
  std::string yaml = test::kEditorPipeline;
  yaml.replace(yaml.find("  deform:    { plugin: influence }\n"), std::string("  deform:    { plugin: influence }\n").size(), "");
  test::write_file(dir / "no-deform.yaml", yaml);
  const auto r = test::run_cohandle("serve '" + (dir / "no-deform.yaml") + "' --port 0 --quiet --no-cache");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("needs a 'deform' stage"), std::string::npos) << r.err;
}

TEST(ServeCommand, refuses_a_port_out_of_range) {
  test::TempDir dir;
  test::write_file(dir / "editor.yaml", test::kEditorPipeline);
  const auto r = test::run_cohandle("serve '" + (dir / "editor.yaml") + "' --port 70000 --quiet --no-cache");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--port"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cohandle

// cohandle report: the page of a run and of a sweep holds their data; bad folders fail cleanly.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/report/mesh_payload.h"
#include "cohandle/report/report.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using namespace cohandle;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

// The smallest run with every product a report shows.
const fs::path kPipeline = fs::path(COHANDLE_SOURCE_DIR) / "tests" / "report" / "tiny.yaml";

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    fs::copy_file(kPipeline, *dir_ / "p.yaml");
    auto r = run_cohandle("run p.yaml --out run --quiet", dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string run_dir() { return *dir_ / "run"; }
  static TempDir* dir_;
};
TempDir* ReportTest::dir_ = nullptr;

// The temporary files write_report may leave in `folder` (there must be none).
int temporary_files(const fs::path& folder) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(folder)) n += e.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

void expect_mesh_decodes(const nlohmann::json& mesh) {
  ASSERT_TRUE(mesh.is_object());
  const int vertices = mesh["vertices"].get<int>(), faces = mesh["faces"].get<int>();
  EXPECT_GT(vertices, 3);
  EXPECT_GT(faces, 1);
  const auto positions = base64_decode(mesh["positions"].get<std::string>());
  const auto indices = base64_decode(mesh["indices"].get<std::string>());
  ASSERT_EQ(positions.size(), static_cast<std::size_t>(vertices) * 12);
  ASSERT_EQ(indices.size(), static_cast<std::size_t>(faces) * 12);
  for (std::size_t i = 0; i < indices.size(); i += 4) {
    const std::uint32_t v = indices[i] | (indices[i + 1] << 8) | (indices[i + 2] << 16) | (static_cast<std::uint32_t>(indices[i + 3]) << 24);
    ASSERT_LT(v, static_cast<std::uint32_t>(vertices));
  }
}

TEST_F(ReportTest, RunReportEmbedsResultsEditsConditionalsAndViews) {
  if (!COHANDLE_HAVE_REPORT_BUNDLE) GTEST_SKIP() << "the report bundle is not built (no node/npm at configure time)";
  auto r = run_cohandle("report '" + run_dir() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 edits, 2 3D views"), std::string::npos) << r.out;
  const std::string html = read_file(run_dir() + "/report.html");
  EXPECT_EQ(temporary_files(run_dir()), 0);
  // Self-contained: the bundle is inlined, nothing is loaded from elsewhere.
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("cohandleReport"), std::string::npos);
  const nlohmann::json data = report_data_from_html(html);
  EXPECT_EQ(data["kind"], "run");
  EXPECT_EQ(data["title"], "run");
  ASSERT_EQ(data["results"]["runs"].size(), 1u);
  EXPECT_EQ(data["results"]["runs"][0]["metrics"]["collection.shapes"], 8);
  ASSERT_EQ(data["edits"].size(), 2u);
  const nlohmann::json& edit = data["edits"][0];
  EXPECT_EQ(edit["folder"], "edits/0-car-01");
  EXPECT_EQ(edit["plugin"], "lp");
  EXPECT_EQ(edit["deformer"], "influence");
  EXPECT_TRUE(edit["propagate_seconds"].is_number());
  EXPECT_TRUE(edit["deform"]["solve_seconds"].is_number());
  EXPECT_EQ(edit["handle_roles"]["wheel-front-left:radial"], "user-edited");
  EXPECT_EQ(edit["user_values"][0]["requested"], "+20%");
  // The strongest conditionals, named by their handles.
  ASSERT_TRUE(data["conditionals"].is_object());
  const nlohmann::json& items = data["conditionals"]["items"];
  ASSERT_FALSE(items.empty());
  EXPECT_LE(items.size(), 8u);
  for (const auto& c : items) {
    EXPECT_NE(c["dependent"]["name"].get<std::string>().find(':'), std::string::npos);
    EXPECT_FALSE(c["dependent"]["dof"].get<std::string>().empty());
    EXPECT_TRUE(c["residual_std"].is_number());
  }
  // Before and after, model and handles, each decodes to consistent arrays.
  ASSERT_EQ(data["views"].size(), 2u);
  for (const auto& view : data["views"]) {
    for (const char* side : {"before", "after"}) {
      expect_mesh_decodes(view[side]["mesh"]);
      expect_mesh_decodes(view[side]["handles"]);
      EXPECT_FALSE(view[side]["handles"]["labels"].empty());
    }
    EXPECT_EQ(view["before"]["mesh"]["vertices"], view["after"]["mesh"]["vertices"]);
    EXPECT_NE(view["before"]["mesh"]["positions"], view["after"]["mesh"]["positions"]);  // the edit moved it
  }
}

TEST_F(ReportTest, OptionsChooseTheFileTheViewsAndTheConditionals) {
  if (!COHANDLE_HAVE_REPORT_BUNDLE) GTEST_SKIP() << "the report bundle is not built (no node/npm at configure time)";
  TempDir out;
  auto r = run_cohandle("report '" + run_dir() + "' --out '" + (out / "r.html") + "' --views 1 --top 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json data = report_data_from_html(read_file(out / "r.html"));
  EXPECT_EQ(data["views"].size(), 1u);
  EXPECT_EQ(data["edits"].size(), 2u);
  EXPECT_LE(data["conditionals"]["items"].size(), 2u);
  EXPECT_NE(r.err.find("3D views of the first 1 of 2"), std::string::npos) << r.err;
}

TEST_F(ReportTest, LargeMeshesAreDecimatedWithANote) {
  ReportOptions options;
  options.max_faces = 500;
  const nlohmann::json data = report_data(run_dir(), options);
  ASSERT_FALSE(data["views"].empty());
  const nlohmann::json& before = data["views"][0]["before"]["mesh"];
  const nlohmann::json& after = data["views"][0]["after"]["mesh"];
  EXPECT_LE(before["faces"].get<int>(), 500);
  EXPECT_EQ(before["vertices"], after["vertices"]);  // one clustering for both sides
  expect_mesh_decodes(before);
  bool noted = false;
  for (const auto& n : data["notes"]) noted = noted || n.get<std::string>().find("decimated") != std::string::npos;
  EXPECT_TRUE(noted) << data["notes"].dump();
}

// A sweep's folder as cohandle sweep writes it, two runs, one of them a copy of the real run.
TEST_F(ReportTest, SweepReportHoldsTheResultsTableAndEveryRunsEdits) {
  if (!COHANDLE_HAVE_REPORT_BUNDLE) GTEST_SKIP() << "the report bundle is not built (no node/npm at configure time)";
  TempDir sweep;
  for (const char* folder : {"000-aaaaaaaa", "003-dddddddd"}) {
    fs::copy(run_dir(), sweep / folder, fs::copy_options::recursive);
    fs::remove(sweep / (std::string(folder) + "/report.html"));
  }
  write_file(sweep / "001-bbbbbbbb/results.json",
             R"({"metrics": {"cluster.accuracy": 0.5, "collection.shapes": 7}, "stages": [{"stage": "cluster", "seconds": 0.25}], "seconds": 1.5})");
  const nlohmann::json runs = {
      {{"folder", "000-aaaaaaaa"}, {"point", 0}, {"values", {{"collection.count", 5}}}, {"status", "ok"}},
      {{"folder", "001-bbbbbbbb"}, {"point", 1}, {"values", {{"collection.count", 7}}}, {"status", "ok"}},
      {{"folder", "002-cccccccc"}, {"point", 2}, {"values", {{"collection.count", 9}}}, {"status", "failed"},
       {"error", "on purpose"}},
      {{"folder", "003-dddddddd"}, {"point", 3}, {"values", {{"collection.count", 8}}}, {"status", "ok"}}};
  write_file(sweep / "sweep.json", nlohmann::json({{"name", "sizes"}, {"keys", {"collection.count"}}, {"runs", runs}}).dump());
  auto r = run_cohandle("report '" + sweep.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json data = report_data_from_html(read_file(sweep / "report.html"));
  EXPECT_EQ(data["kind"], "sweep");
  EXPECT_EQ(data["title"], "sizes");
  // The table is what cohandle results --format json prints.
  auto results = run_cohandle("results '" + sweep.path().string() + "' --format json");
  ASSERT_EQ(results.exit_code, 0) << results.err;
  nlohmann::json expected = nlohmann::json::parse(results.out);
  EXPECT_EQ(data["results"]["runs"], expected["runs"]);
  ASSERT_EQ(data["results"]["runs"].size(), 4u);
  EXPECT_EQ(data["results"]["runs"][2]["status"], "failed");
  ASSERT_EQ(data["edits"].size(), 4u);
  EXPECT_EQ(data["edits"][0]["run"], "000-aaaaaaaa");
  EXPECT_EQ(data["edits"][0]["folder"], "000-aaaaaaaa/edits/0-car-01");
  EXPECT_EQ(data["edits"][0]["values"]["collection.count"], 5);
  EXPECT_EQ(data["edits"][2]["run"], "003-dddddddd");
  EXPECT_EQ(data["conditionals"]["run"], "000-aaaaaaaa");
  // Every run's first edit before any run's second.
  ASSERT_EQ(data["views"].size(), 4u);
  const std::vector<std::pair<std::string, int>> order = {
      {"000-aaaaaaaa", 0}, {"003-dddddddd", 0}, {"000-aaaaaaaa", 1}, {"003-dddddddd", 1}};
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(data["views"][i]["run"], order[i].first) << i;
    EXPECT_EQ(data["views"][i]["task"], order[i].second) << i;
  }
}

TEST(Report, AFolderThatIsNeitherARunNorASweepFailsAndWritesNothing) {
  TempDir dir;
  write_file(dir / "notes.txt", "not a run");
  auto r = run_cohandle("report '" + dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("neither sweep.json nor results.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_EQ(temporary_files(dir.path()), 0);
  r = run_cohandle("report '" + (dir / "missing") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no such folder"), std::string::npos) << r.err;
}

TEST(Report, ABrokenEditPlanNamesTheFileAndLeavesNoReport) {
  TempDir dir;
  write_file(dir / "results.json", R"({"metrics": {}, "stages": [], "seconds": 1})");
  write_file(dir / "edits/0-car-00/edit_plan.json", R"({"kind": "edit", "handles": [)");
  auto r = run_cohandle("report '" + dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("edit_plan.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_EQ(temporary_files(dir.path()), 0);
}

TEST(Report, AMissingBundleIsNamedWithTheFix) {
  TempDir dir, empty;
  EXPECT_THROW(write_report((empty / "missing"), ReportOptions{}), InputError);  // the folder is checked first
  write_file(dir / "results.json", R"({"metrics": {}, "stages": [], "seconds": 1})");
  ReportOptions options;
  options.bundle_dir = empty.path().string();
  try {
    write_report(dir.path().string(), options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cohandle-report.js"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cohandle_web"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_THROW(find_report_bundle((empty.path() / "bin" / "cohandle").string()), InputError);
}

TEST(Report, TheDataBlockCannotBeEndedByTheData) {
  const nlohmann::json data = {{"title", "</script><b>x</b>"}, {"notes", {"a </SCRIPT> b"}}};
  const std::string html = report_html(data, "console.log(1);", "body { margin: 0 }");
  EXPECT_EQ(html.find("</script><b>"), std::string::npos);
  EXPECT_EQ(report_data_from_html(html), data);
  EXPECT_THROW(report_html(data, "x = '</script>';", ""), InputError);
  EXPECT_THROW(report_html(data, "", "a::after { content: '</style>' }"), InputError);
  EXPECT_THROW(report_data_from_html("<html></html>"), InputError);
}

TEST(MeshPayload, Base64RoundTripsEveryLength) {
  EXPECT_EQ(base64_encode("", 0), "");
  EXPECT_TRUE(base64_decode("").empty());
  for (std::size_t n = 1; n < 10; ++n) {
    std::vector<unsigned char> bytes;
    for (std::size_t i = 0; i < n; ++i) bytes.push_back(static_cast<unsigned char>(37 * i + 250));
    const std::string text = base64_encode(bytes.data(), bytes.size());
    EXPECT_EQ(text.size() % 4, 0u);
    EXPECT_EQ(base64_decode(text), bytes);
  }
  EXPECT_EQ(base64_encode("Man", 3), "TWFu");
  EXPECT_EQ(base64_encode("Ma", 2), "TWE=");
  EXPECT_THROW(base64_decode("TW@u"), InputError);
  EXPECT_THROW(base64_decode("TWF"), InputError);
}

TEST(MeshPayload, ClusteringKeepsSmallMeshesAndBoundsLargeOnes) {
  // A 60 x 60 grid of squares: 7200 triangles.
  Mesh grid;
  const int n = 61;
  grid.V.resize(n * n, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) grid.V.row(i * n + j) << i / 60.0, j / 60.0, 0.0;
  }
  grid.F.resize(2 * 60 * 60, 3);
  int f = 0;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      const int a = i * n + j;
      grid.F.row(f++) << a, a + n, a + 1;
      grid.F.row(f++) << a + 1, a + n, a + n + 1;
    }
  }
  grid.labels.assign(static_cast<std::size_t>(grid.F.rows()), "plane");
  const VertexClustering same = cluster_vertices(grid, 10000);
  EXPECT_FALSE(same.decimated);
  EXPECT_EQ(same.faces.rows(), grid.F.rows());
  const VertexClustering small = cluster_vertices(grid, 1000);
  EXPECT_TRUE(small.decimated);
  EXPECT_LE(small.faces.rows(), 1000);
  EXPECT_GT(small.faces.rows(), 100);
  const nlohmann::json payload = mesh_payload(grid, small);
  EXPECT_EQ(payload["vertices"], small.merged);
  EXPECT_EQ(payload["labels"], nlohmann::json::array({"plane"}));
  EXPECT_EQ(base64_decode(payload["face_labels"].get<std::string>()).size(), static_cast<std::size_t>(small.faces.rows()) * 4);
  // Merged vertices are means of their cell's vertices, so they stay inside the grid.
  const auto bytes = base64_decode(payload["positions"].get<std::string>());
  for (std::size_t i = 0; i < bytes.size(); i += 4) {
    float x;
    std::memcpy(&x, &bytes[i], 4);
    EXPECT_GE(x, -1e-6f);
    EXPECT_LE(x, 1.0f + 1e-6f);
  }
  Mesh other = grid;
  other.V.conservativeResize(10, 3);
  EXPECT_THROW(mesh_payload(other, small), InputError);
}

}  // namespace

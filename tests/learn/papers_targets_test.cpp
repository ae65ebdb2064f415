// The papers' default pipelines on their generated collections (19 cars, 19 airplanes) meet the
// targets docs/learning.md measures them against: cluster accuracy >= 0.9 and coupling recall
// >= 0.75.
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace {

using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;

TEST(PapersTargets, the_default_cars_and_airplanes_pipelines_cluster_and_recall_their_couplings) {
  for (const char* family : {"cars", "airplanes"}) {
    TempDir dir;
    const std::string pipeline = std::string(COHANDLE_SOURCE_DIR) + "/pipelines/yk14-" + family + ".yaml";
    auto r = run_cohandle("run " + pipeline + " --quiet --no-cache --threads 2 --out out", dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << family << ": " << r.err;
    const nlohmann::json metrics = nlohmann::json::parse(read_file(dir / "out/results.json")).at("metrics");
    EXPECT_GE(metrics.at("cluster.accuracy").get<double>(), 0.9) << family << "\n" << metrics.dump(1);
    EXPECT_GE(metrics.at("learn.coupling_recall").get<double>(), 0.75) << family << "\n" << metrics.dump(1);
    // Each recalled coupling has a statistic of its own (one_coupling_per_statistic).
    std::set<int> ranks;
    int recalled = 0;
    for (const auto& [name, value] : metrics.items()) {
      if (name.rfind("learn.coupling_recalled_at.", 0) != 0 || value.get<int>() < 0) continue;
      ranks.insert(value.get<int>());
      ++recalled;
    }
    EXPECT_EQ(recalled, metrics.at("learn.couplings_recalled").get<int>()) << family;
    EXPECT_EQ(ranks.size(), static_cast<std::size_t>(recalled)) << family;
  }
}

}  // namespace

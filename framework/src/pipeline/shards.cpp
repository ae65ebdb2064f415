#include "cohandle/pipeline/shards.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "cohandle/error.h"

namespace cohandle {

ShardSpec parse_shard(const std::string& text, const std::string& option) {
  auto fail = [&]() -> ShardSpec {
    throw InputError(option + " " + text + ": expected i/N with 0 <= i < N (e.g. " + option +
                     " 0/4 for the first of four shards)");
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 >= text.size()) return fail();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  if (a.find_first_not_of("0123456789") != std::string::npos || b.find_first_not_of("0123456789") != std::string::npos ||
      a.size() > 9 || b.size() > 9) {
    return fail();
  }
  ShardSpec s;
  s.index = std::stoi(a);
  s.count = std::stoi(b);
  if (s.count < 1 || s.index >= s.count) return fail();
  return s;
}

std::string to_string(ShardPhase phase) {
  switch (phase) {
    case ShardPhase::Shapes: return "shapes";
    case ShardPhase::Learn: return "learn";
    case ShardPhase::Tasks: return "tasks";
  }
  return "shapes";
}

ShardPhase parse_shard_phase(const std::string& text, const std::string& option) {
  for (ShardPhase phase : {ShardPhase::Shapes, ShardPhase::Learn, ShardPhase::Tasks}) {
    if (text == to_string(phase)) return phase;
  }
  throw InputError(option + " " + text + ": expected shapes (the per-shape stages, with --shard i/N), learn (the "
                   "collection-wide stages, one process) or tasks (the tasks' work on the models of --shard i/N)");
}

bool has_task_phase(const Pipeline& pipeline) {
  if (pipeline.stage(StageKind::Propagate) == nullptr) return false;
  return std::any_of(pipeline.tasks.begin(), pipeline.tasks.end(),
                     [](const TaskSpec& t) { return t.task.kind != TaskKind::Reconstruct; });
}

std::vector<int> assign_shards(const std::vector<std::size_t>& sizes, int count) {
  if (count < 1) throw InputError("shards: count = " + std::to_string(count) + " must be >= 1");
  std::vector<std::size_t> order(sizes.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });
  std::vector<unsigned long long> load(static_cast<std::size_t>(count), 0);
  std::vector<std::size_t> items(static_cast<std::size_t>(count), 0);
  std::vector<int> shard(sizes.size(), 0);
  for (std::size_t i : order) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < load.size(); ++k) {
      // The emptiest shard; among equals the one with fewer items, then the lower index.
      if (load[k] < load[best] || (load[k] == load[best] && items[k] < items[best])) best = k;
    }
    shard[i] = static_cast<int>(best);
    load[best] += sizes[i];
    ++items[best];
  }
  return shard;
}

std::string format_shard_summary(const ShardSummary& s) {
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f", s.seconds);
  if (s.shard.phase == ShardPhase::Learn) {
    return std::string("learn: collection-wide stages ") + (s.learn_cached ? "cached" : "computed") + ", " + seconds + " s";
  }
  if (s.shard.phase == ShardPhase::Tasks) {
    return "tasks shard " + std::to_string(s.shard.index) + "/" + std::to_string(s.shard.count) + ": " +
           std::to_string(s.shapes) + " models, " + std::to_string(s.computed + s.loaded) + " edits (" +
           std::to_string(s.computed) + " computed, " + std::to_string(s.loaded) + " cached), learned model " +
           (s.learn_cached ? "cached" : "computed") + ", " + seconds + " s";
  }
  std::string text = "shard " + std::to_string(s.shard.index) + "/" + std::to_string(s.shard.count) + ": " +
                     std::to_string(s.shapes) + " shapes";
  if (s.already_complete) return text + ", already complete (nothing to do), " + seconds + " s";
  text += " (" + std::to_string(s.computed) + " computed, " + std::to_string(s.loaded) + " cached), segmentation " +
          (s.segment_cached ? "cached" : "computed") + ", " + seconds + " s";
  return text;
}

}  // namespace cohandle

#pragma once
// frugal::experiment — running many closed-loop simulations: a key per configuration, a store of
// finished runs (one JSON file per run, written atomically, so an interrupted study resumes where it
// stopped and never sees a half-written result), and a pool of worker threads with a progress bar.
//
// Each run builds its own Model, Simulator and controller inside the run function, so runs share no
// MuJoCo state (MuJoCo is thread-safe with separate mjModel/mjData).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "experiment/run.hpp"
#include "experiment/shard.hpp"

namespace frugal::experiment {

// What executes one run. The CLI always uses run_simulation; tests inject cheap deterministic fakes.
using RunFunction = std::function<RunSummary(const RunConfig& config, const std::string& out_dir)>;

// Stable, readable file-name-safe key of a configuration: the swept parameters in clear
// (f, k, r, noise, seed, warm start, duration) followed by a 64-bit FNV-1a hash of the whole
// configuration's JSON, so any other difference (robot, QP settings, square, ...) changes the key too.
std::string run_key(const RunConfig& config);
std::uint64_t fnv1a64(std::string_view text);

// Finished runs of one study: dir/<key>.json = {"key", "config", "summary"}. Lookups also search the
// read-only directories given (other studies of the same output), so a configuration already run by
// one study is not run again by another.
class RunStore {
 public:
  explicit RunStore(std::string dir, std::vector<std::string> also_read = {});
  // The stored summary of that key when its stored configuration equals config; nullopt otherwise
  // (missing, unreadable or from a different configuration: the run is done again).
  std::optional<RunSummary> find(const std::string& key, const RunConfig& config) const;
  // Atomic. shard: the share that ran it ("I/N"), kept in the file as "shard" when not empty.
  void save(const std::string& key, const RunConfig& config, const RunSummary& summary,
            const std::string& shard = "") const;
  std::string path(const std::string& key) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::vector<std::string> also_read_;
};

struct RunJob {
  RunConfig config;
  std::string key;       // empty: run_key(config)
  std::string out_dir;   // passed to the run function (trajectory files); usually empty
  bool cache = true;     // false: always executed (timing re-measurements), never read from the store
};

struct BatchStats {
  int executed = 0;      // runs actually simulated by this call
  int reused = 0;        // runs found in the store
  double wall_s = 0;
};

struct BatchOptions {
  int jobs = 1;                 // worker threads (≥ 1)
  std::string label;            // shown in the progress line
  bool progress = true;         // progress on stderr: a bar with ETA on a TTY, periodic lines otherwise
  // Sharded (shard.hpp): only the runs this share owns are executed. The others' must be in the store:
  // with wait_poll_s > 0 the batch polls the store every wait_poll_s seconds until they are; with 0 it
  // throws ShardStop (again) once its own runs are stored. Jobs with cache = false owned by another share
  // cannot be waited for (they are never read from the store): ShardStop (not again).
  Shard shard;
  double wait_poll_s = 0;
};

// Runs every job not already in the store, on options.jobs threads, saving each result as soon as it
// is finished. Returns the summaries in job order. If a run throws, no new runs are started, the
// finished ones stay saved, and the first error is rethrown (naming the run's key).
std::vector<RunSummary> run_batch(const std::vector<RunJob>& jobs, const RunStore& store, const RunFunction& run,
                                  const BatchOptions& options, BatchStats* stats = nullptr);

// Number of hardware threads (≥ 1).
int default_jobs();

}  // namespace frugal::experiment

#pragma once
// A study's runs split over processes or machines: `frugal study NAME --shard I/N` executes only the
// runs it owns and stores them in the study's store (DIR/<study>/runs/), which every share and the
// compose step (the same command without --shard) read. docs/studies_at_scale.md.
//
// Ownership is by the run's key (run_key: the swept parameters and a hash of the whole configuration):
// share I of N owns the runs with fnv1a64(key) mod N = I - 1. So the split is the same on every machine,
// does not depend on the order a study enumerates its runs in, on --jobs, or on what is stored already,
// and every run has exactly one owner.
#include <stdexcept>
#include <string>

namespace frugal::experiment {

struct Shard {
  int index = 0;  // I, 1-based (as Slurm's --array=1-N); 0: not sharded
  int count = 0;  // N
  bool active() const { return count > 0; }
  // Whether this share executes the run of that key (every run when not sharded).
  bool owns(const std::string& key) const;
  std::string str() const;  // "I/N"
};
constexpr int kMaxShards = 100000;
// "I/N" with 1 <= I <= N <= kMaxShards; throws std::invalid_argument naming the flag, the value and the range.
Shard parse_shard(const std::string& text);

// Thrown where a share cannot go on. Its own runs up to there are stored.
//   again = true: a batch has runs of other shares that are not stored yet, and the study's next runs
//     (or its composition) need them: run the share again when the others are done (or with --wait).
//   again = false: this share has done all it can (what is left runs in other shares or in the compose
//     step: timing re-measurements, runs that write trajectory files of another share).
class ShardStop : public std::runtime_error {
 public:
  ShardStop(const std::string& what, bool again) : std::runtime_error(what), again_(again) {}
  bool again() const { return again_; }

 private:
  bool again_;
};

// The CLI's exit status of a share stopped with again = true (EX_TEMPFAIL: try again later); a share
// that has done its part exits with 0.
constexpr int kShardAgainExitCode = 75;

}  // namespace frugal::experiment

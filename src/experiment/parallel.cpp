#include "experiment/parallel.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "experiment/io.hpp"
#include "qp/stopwatch.hpp"

namespace frugal::experiment {

namespace fs = std::filesystem;
using Clock = qp::Stopwatch::Clock;

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

namespace {

// %g without characters that are awkward in file names ('+').
std::string compact(double x) {
  std::string s = fmt::format("{:g}", x);
  std::string out;
  for (const char c : s)
    if (c != '+') out += c;
  return out;
}

std::string format_duration(double seconds) {
  if (!(seconds >= 0)) return "--:--";
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

// Thread-safe progress on stderr. On a terminal one line redrawn in place (bar, counts, ETA);
// otherwise (logs, CI) a plain line at most every 10 s and one at the end.
class Progress {
 public:
  Progress(std::string label, int total, bool enabled)
      : label_(std::move(label)), total_(total), enabled_(enabled && total > 0), tty_(::isatty(2) == 1),
        start_(Clock::now()), last_print_(start_) {}

  void done(bool fell) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (fell) ++fell_;
    if (!enabled_) return;
    const auto now = Clock::now();
    if (tty_) {
      print_line(now, false);
    } else if (now - last_print_ > std::chrono::seconds(10) || done_ == total_) {
      print_line(now, true);
      last_print_ = now;
    }
  }

  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (enabled_ && tty_) std::fputc('\n', stderr);
  }

 private:
  void print_line(Clock::time_point now, bool newline) {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = done_ > 0 ? elapsed / done_ * (total_ - done_) : -1;
    const std::string fell = fell_ > 0 ? fmt::format(", {} fell", fell_) : "";
    if (tty_) {
      constexpr int width = 30;
      const int filled = total_ > 0 ? width * done_ / total_ : width;
      fmt::print(stderr, "\r{:<12} [{}{}] {}/{} runs{}  elapsed {}  ETA {}   ", label_, std::string(filled, '#'),
                 std::string(width - filled, '.'), done_, total_, fell, format_duration(elapsed),
                 format_duration(eta));
    } else {
      fmt::print(stderr, "{}: {}/{} runs{}, elapsed {}, ETA {}{}", label_, done_, total_, fell,
                 format_duration(elapsed), format_duration(eta), newline ? "\n" : "");
    }
    std::fflush(stderr);
  }

  std::mutex mutex_;
  std::string label_;
  int total_ = 0, done_ = 0, fell_ = 0;
  bool enabled_, tty_;
  Clock::time_point start_, last_print_;
};

// A sharded batch after its own runs: the other shares' runs from the store, waited for or not.
void settle_other_shares(const std::vector<RunJob>& jobs, const std::vector<std::string>& keys, std::vector<int> others,
                         const RunStore& store, const BatchOptions& options, std::vector<RunSummary>& results,
                         int executed) {
  const std::string where = fmt::format("shard {}, {}", options.shard.str(), options.label.empty() ? "batch" : options.label);
  if (options.progress)
    fmt::print(stderr, "{}: ran {} of {} runs ({} stored already, {} of other shares)\n", where, executed, jobs.size(),
               jobs.size() - executed - others.size(), others.size());
  const auto uncached = std::find_if(others.begin(), others.end(), [&](int i) { return !jobs[i].cache; });
  if (uncached != others.end())
    throw ShardStop(fmt::format("{}: this share's part is done; run {} and {} other(s) are executed by their own "
                                "shares or by the compose step (they write files, or are re-measured)",
                                where, keys[*uncached], others.size() - 1),
                    false);
  auto collect = [&] {
    std::vector<int> still;
    for (const int i : others) {
      if (auto found = store.find(keys[i], jobs[i].config)) results[i] = *found;
      else still.push_back(i);
    }
    others.swap(still);
  };
  collect();
  if (others.empty() || !(options.wait_poll_s > 0)) {
    if (!others.empty())
      throw ShardStop(fmt::format("{}: {} run(s) of other shares are not stored yet (this share's are): run this "
                                  "share again when they are (or with --wait); compose without --shard",
                                  where, others.size()),
                      true);
    return;
  }
  auto last_line = Clock::now();
  while (!others.empty()) {
    std::this_thread::sleep_for(std::chrono::duration<double>(options.wait_poll_s));
    collect();
    if (options.progress && Clock::now() - last_line > std::chrono::seconds(60)) {
      fmt::print(stderr, "{}: waiting for {} run(s) of other shares\n", where, others.size());
      last_line = Clock::now();
    }
  }
}

}  // namespace

std::string run_key(const RunConfig& c) {
  const auto& k = c.controller;
  const std::string hash = fmt::format("{:016x}", fnv1a64(to_json(c).dump()));
  return fmt::format("f{}_k{}_r{}_n{}_s{}_{}_d{}_{}", compact(k.control_frequency_hz), compact(k.hand.gain),
                     k.update_ratio, compact(k.noise), k.seed, k.warm_start ? "warm" : "cold", compact(c.duration_s),
                     hash);
}

RunStore::RunStore(std::string dir, std::vector<std::string> also_read)
    : dir_(std::move(dir)), also_read_(std::move(also_read)) {
  if (dir_.empty()) throw std::invalid_argument("RunStore: empty directory");
}

std::string RunStore::path(const std::string& key) const { return (fs::path(dir_) / (key + ".json")).string(); }

std::optional<RunSummary> RunStore::find(const std::string& key, const RunConfig& config) const {
  // Compared as text: non-finite numbers become null in JSON, on both sides alike.
  const std::string wanted = to_json(config).dump();
  std::vector<std::string> dirs{dir_};
  dirs.insert(dirs.end(), also_read_.begin(), also_read_.end());
  for (const auto& d : dirs) {
    const fs::path p = fs::path(d) / (key + ".json");
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(read_file(p.string()));
      if (j.at("config").dump() != wanted) continue;  // same key, other configuration: never reuse
      return summary_from_json(j.at("summary"));
    } catch (const std::exception& e) {
      // Files are written atomically, so this is a foreign or outdated file: run again, say so.
      fmt::print(stderr, "frugal: ignoring unreadable stored run '{}': {}\n", p.string(), e.what());
    }
  }
  return std::nullopt;
}

void RunStore::save(const std::string& key, const RunConfig& config, const RunSummary& summary,
                    const std::string& shard) const {
  nlohmann::json j = {{"key", key}, {"config", to_json(config)}, {"summary", to_json(summary)}};
  if (!shard.empty()) j["shard"] = shard;
  write_file_atomic(path(key), j.dump(1) + "\n");
}

int default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
}

std::vector<RunSummary> run_batch(const std::vector<RunJob>& jobs, const RunStore& store, const RunFunction& run,
                                  const BatchOptions& options, BatchStats* stats) {
  if (options.jobs < 1) throw std::invalid_argument(fmt::format("run_batch: jobs must be >= 1, got {}", options.jobs));
  if (!run) throw std::invalid_argument("run_batch: no run function");
  const qp::Stopwatch wall;
  const int n = static_cast<int>(jobs.size());
  std::vector<RunSummary> results(jobs.size());
  std::vector<std::string> keys(jobs.size());
  std::vector<int> todo;
  BatchStats local;
  for (int i = 0; i < n; ++i) {
    keys[i] = jobs[i].key.empty() ? run_key(jobs[i].config) : jobs[i].key;
    if (jobs[i].cache) {
      if (auto found = store.find(keys[i], jobs[i].config)) {
        results[i] = *found;
        ++local.reused;
        continue;
      }
    }
    todo.push_back(i);
  }
  // Sharded: the other shares' runs leave the list; they are waited for (or missed) below.
  std::vector<int> others;
  if (options.shard.active()) {
    std::vector<int> mine;
    for (const int i : todo) (options.shard.owns(keys[i]) ? mine : others).push_back(i);
    todo.swap(mine);
  }
  const std::string shard_name = options.shard.active() ? options.shard.str() : "";

  Progress progress(options.label, static_cast<int>(todo.size()), options.progress);
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      if (stop.load()) return;
      const int t = next.fetch_add(1);
      if (t >= static_cast<int>(todo.size())) return;
      const int i = todo[t];
      try {
        RunSummary s = run(jobs[i].config, jobs[i].out_dir);
        store.save(keys[i], jobs[i].config, s, shard_name);
        results[i] = s;
        progress.done(s.fell);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error)
          error = std::make_exception_ptr(std::runtime_error(fmt::format("run {} failed: {}", keys[i], e.what())));
        stop = true;
        return;
      }
    }
  };
  const int threads = std::min<int>(options.jobs, static_cast<int>(todo.size()));
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  progress.finish();
  if (error) std::rethrow_exception(error);
  if (options.shard.active()) settle_other_shares(jobs, keys, others, store, options, results, static_cast<int>(todo.size()));
  local.executed = static_cast<int>(todo.size());
  local.wall_s = wall.elapsed_s();
  if (stats) {
    stats->executed += local.executed;
    stats->reused += local.reused;
    stats->wall_s += local.wall_s;
  }
  return results;
}

}  // namespace frugal::experiment

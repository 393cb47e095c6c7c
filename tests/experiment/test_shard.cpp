// Studies split into shares (--shard I/N, shard.hpp): the split is deterministic and total, a share
// executes only its own runs, a staged study (the frequency study's gain searches and r sweeps) run as
// shares — by rounds, or waiting for each other — stores every run exactly once, and the compose step
// then runs nothing and gives the summary of an unsharded study.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <thread>

#include "experiment/io.hpp"
#include "experiment/parallel.hpp"
#include "experiment/shard.hpp"
#include "experiment/study.hpp"
#include "experiment/study_fake.hpp"

namespace fs = std::filesystem;
using namespace frugal::experiment;
using nlohmann::json;
using frugal::testing::quick_options;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("frugal-test-shard-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::vector<RunJob> ratio_jobs(int n) {
  std::vector<RunJob> jobs;
  for (int r = 1; r <= n; ++r) {
    RunConfig c;
    c.controller.update_ratio = r;
    jobs.push_back({c});
  }
  return jobs;
}

// The stored runs of a directory: key -> the share that ran it ("" when unsharded).
std::map<std::string, std::string> stored_runs(const std::string& runs_dir) {
  std::map<std::string, std::string> out;
  if (!fs::is_directory(runs_dir)) return out;
  for (const auto& e : fs::directory_iterator(runs_dir)) {
    if (e.path().extension() != ".json" || e.path().filename().string()[0] == '.') continue;
    const json j = json::parse(read_file(e.path().string()));
    out[j.at("key").get<std::string>()] = j.value("shard", "");
  }
  return out;
}

// Every stored run of DIR's studies, keyed by study/key.
std::map<std::string, std::string> all_stored_runs(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory())
      for (const auto& [k, s] : stored_runs((e.path() / "runs").string()))
        out[e.path().filename().string() + "/" + k] = s;
  return out;
}

}  // namespace

TEST(Shard, ParsesIOfNAndRejectsAnythingElseNamingTheFlag) {
  const Shard s = parse_shard("3/4");
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
  EXPECT_TRUE(s.active());
  EXPECT_EQ(s.str(), "3/4");
  EXPECT_EQ(parse_shard("1/1").count, 1);
  for (const char* bad : {"0/4", "5/4", "4", "a/b", "1/0", "-1/4", "1/4/2", "", "/4", "2/", " 1/4", "1/1000000", "1.5/4"}) {
    try {
      parse_shard(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--shard '" + std::string(bad) + "'"), std::string::npos) << e.what();
    }
  }
  try {
    parse_shard("0/4");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[1, 4]"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(Shard{}.active());
}

TEST(Shard, EveryKeyHasExactlyOneOwnerByItsHash) {
  for (int n : {1, 2, 3, 7}) {
    std::vector<int> per_share(n, 0);
    for (int i = 0; i < 500; ++i) {
      const std::string key = "f200_k18000_r" + std::to_string(i);
      int owners = 0;
      for (int s = 1; s <= n; ++s)
        if (Shard{s, n}.owns(key)) {
          ++owners;
          ++per_share[s - 1];
          EXPECT_EQ(static_cast<std::uint64_t>(s - 1), fnv1a64(key) % n);  // the documented rule
        }
      EXPECT_EQ(owners, 1) << key << " over " << n;
      EXPECT_TRUE(Shard{}.owns(key));
    }
    for (int c : per_share) EXPECT_GT(c, 500 / n / 2) << "a share far below its fair part";
  }
}

TEST(Shard, AShareRunsOnlyItsOwnRunsAndStopsUntilTheOthersAreStored) {
  const std::string dir = fresh_dir("batch");
  frugal::testing::FakeLoop fake;
  std::mutex m;
  std::vector<std::string> ran;
  const RunFunction run = [&](const RunConfig& c, const std::string& d) {
    std::lock_guard<std::mutex> lock(m);
    ran.push_back(run_key(c));
    return fake(c, d);
  };
  const auto jobs = ratio_jobs(12);
  const RunStore store(dir + "/runs");
  BatchOptions opt;
  opt.jobs = 2;
  opt.progress = false;
  for (int s = 1; s <= 3; ++s) {
    opt.shard = {s, 3};
    ran.clear();
    bool stopped = false;
    try {
      const auto out = run_batch(jobs, store, run, opt);
      // The last share finds every other run stored: the batch is complete, in job order.
      ASSERT_EQ(out.size(), jobs.size());
      for (std::size_t i = 0; i < jobs.size(); ++i) EXPECT_EQ(out[i].update_ratio, static_cast<int>(i) + 1);
    } catch (const ShardStop& e) {
      stopped = true;
      EXPECT_TRUE(e.again());
      EXPECT_NE(std::string(e.what()).find("shard " + opt.shard.str()), std::string::npos) << e.what();
    }
    EXPECT_EQ(stopped, s < 3);
    for (const auto& k : ran) EXPECT_TRUE(opt.shard.owns(k)) << k << " run by share " << s;
  }
  EXPECT_EQ(fake.calls.load(), 12);  // each run once
  const auto stored = stored_runs(dir + "/runs");
  ASSERT_EQ(stored.size(), 12u);
  for (const auto& [key, share] : stored) EXPECT_TRUE(parse_shard(share).owns(key)) << key << " stored by " << share;
  // Unsharded, the same batch reads everything.
  opt.shard = {};
  run_batch(jobs, store, run, opt);
  EXPECT_EQ(fake.calls.load(), 12);
}

TEST(Shard, AnotherSharesUncachedRunIsNotWaitedFor) {
  const std::string dir = fresh_dir("uncached");
  frugal::testing::FakeLoop fake;
  const RunFunction run = [&fake](const RunConfig& c, const std::string& d) { return fake(c, d); };
  auto jobs = ratio_jobs(8);
  for (auto& j : jobs) j.cache = false;
  BatchOptions opt;
  opt.progress = false;
  opt.shard = {1, 2};
  opt.wait_poll_s = 0.01;
  try {
    run_batch(jobs, RunStore(dir + "/runs"), run, opt);
    FAIL() << "expected a stop";
  } catch (const ShardStop& e) {
    EXPECT_FALSE(e.again()) << e.what();
  }
  EXPECT_GT(fake.calls.load(), 0);
  EXPECT_LT(fake.calls.load(), 8);
}

namespace {
// A staged study run by N shares, each invocation as the CLI's: the share's runs, then a stop or the
// end. by_rounds: every share once per round until none asks to be run again (how a job array is
// resubmitted); otherwise the N shares at once, each waiting for the others' runs (--wait).
void run_shares(StudyKind kind, const StudyOptions& base, int n, bool by_rounds, int* rounds = nullptr) {
  const auto share = [&](int s, double poll) {
    StudyOptions o = base;
    o.shard = {s, n};
    o.shard_wait_poll_s = poll;
    try {
      run_study(kind, o);
      return false;
    } catch (const ShardStop& e) {
      return e.again();
    }
  };
  if (by_rounds) {
    for (int round = 1; round <= 100; ++round) {
      bool again = false;
      for (int s = 1; s <= n; ++s) again = share(s, 0) || again;
      if (!again) {
        if (rounds) *rounds = round;
        return;
      }
    }
    FAIL() << "the shares did not finish in 100 rounds";
  }
  std::vector<std::thread> threads;
  std::atomic<int> again{0};
  for (int s = 1; s <= n; ++s) threads.emplace_back([&, s] { again += share(s, 0.005); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(again.load(), 0) << "a waiting share stopped";
}

// A summary without its wall-clock fields.
json without_wall_time(json j) {
  if (j.is_object()) {
    j.erase("wall_time_s");
    for (auto& [k, v] : j.items()) v = without_wall_time(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = without_wall_time(v);
  }
  return j;
}
}  // namespace

TEST(Shard, AStagedStudyInSharesStoresEachRunOnceAndComposesAsUnsharded) {
  frugal::testing::FakeLoop plain_fake;
  const std::string plain = fresh_dir("plain");
  const json expected = run_study(StudyKind::Frequency, quick_options(plain, plain_fake));
  const int plain_calls = plain_fake.calls.load();
  for (const bool by_rounds : {true, false}) {
    const std::string dir = fresh_dir(by_rounds ? "rounds" : "waiting");
    frugal::testing::FakeLoop fake;
    const StudyOptions o = quick_options(dir, fake);
    int rounds = 0;
    run_shares(StudyKind::Frequency, o, 3, by_rounds, &rounds);
    if (by_rounds) EXPECT_GT(rounds, 2) << "the frequency study has stages: gain searches, then r sweeps";
    EXPECT_EQ(fake.calls.load(), plain_calls) << "every run once, none twice";
    const auto stored = all_stored_runs(dir);
    std::set<std::string> keys, plain_keys;
    for (const auto& [k, share] : stored) keys.insert(k);
    for (const auto& [k, share] : all_stored_runs(plain)) plain_keys.insert(k);
    EXPECT_EQ(keys, plain_keys) << "the same runs as unsharded";
    for (const auto& [key, share] : stored)
      EXPECT_TRUE(parse_shard(share).owns(key.substr(key.find('/') + 1))) << key << " stored by " << share;
    // The compose step: nothing left to run, the unsharded summary.
    const json composed = run_study(StudyKind::Frequency, o);
    EXPECT_EQ(fake.calls.load(), plain_calls);
    EXPECT_EQ(without_wall_time(composed), without_wall_time(expected));
    EXPECT_EQ(without_wall_time(json::parse(read_file(dir + "/frequency/summary.json"))),
              without_wall_time(json::parse(read_file(plain + "/frequency/summary.json"))));
  }
}

TEST(Shard, AllStopsBeforeTheSequentialHeadlineWhichIsNotSharded) {
  const std::string dir = fresh_dir("all");
  frugal::testing::FakeLoop fake;
  StudyOptions o = quick_options(dir, fake);
  o.timing_repetitions = 2;
  o.shard = {1, 2};
  EXPECT_THROW(run_study(StudyKind::Headline, o), std::invalid_argument);
  o.shard = {};
  run_shares(StudyKind::All, o, 2, false);
  for (const char* f : {"noise/summary.json", "ratio/summary.json", "frequency/summary.json"})
    EXPECT_TRUE(fs::is_regular_file(dir + "/" + std::string(f))) << f;
  // The cheapest search is the tuner, whose finalists are re-measured sequentially: its summary comes
  // with the compose step.
  for (const char* f : {"cheapest/summary.json", "headline/summary.json", "square/summary.json", "push/summary.json",
                        "summary.json"})
    EXPECT_FALSE(fs::exists(dir + "/" + std::string(f))) << f << ": not a share's";
  // The compose step runs the tuner's sequential re-measurement, the square and the push study,
  // nothing before.
  const auto before = all_stored_runs(dir);
  run_study(StudyKind::All, o);
  for (const auto& [key, share] : all_stored_runs(dir))
    if (!before.count(key))
      EXPECT_TRUE(key.rfind("cheapest/", 0) == 0 || key.rfind("headline/", 0) == 0 || key.rfind("square/", 0) == 0 ||
                  key.rfind("push/", 0) == 0)
          << key;
  EXPECT_TRUE(fs::is_regular_file(dir + "/report.md"));
}

TEST(Shard, BadShardOptionsAreClearErrors) {
  frugal::testing::FakeLoop fake;
  StudyOptions o = quick_options(fresh_dir("bad"), fake);
  o.shard = {5, 4};
  EXPECT_THROW(validate(o), std::invalid_argument);
  o.shard = {1, 4};
  o.shard_wait_poll_s = -1;
  EXPECT_THROW(validate(o), std::invalid_argument);
}

// Shares on several machines write into one DIR: a temporary of another machine is never removed
// (its PID means nothing here), one of this machine's dead process is.
TEST(Shard, StaleTemporariesOfOtherMachinesAreKept) {
  const std::string dir = fresh_dir("temporaries");
  const std::string dead = std::to_string(0x3ffffff0);  // above Linux's PID range: no such process
  const std::string other = dir + "/.f200_k18000.json@another-host.tmp." + dead + ".0";
  write_file_atomic(other, "theirs");
  // This machine's name, as write_file_atomic puts it in its temporaries.
  const std::string mine_suffix = unique_temporary_suffix();
  const std::string mine = dir + "/.a.json" + mine_suffix.substr(0, mine_suffix.find(".tmp.")) + ".tmp." + dead + ".0";
  write_file_atomic(mine, "ours, dead");
  EXPECT_EQ(remove_stale_temporaries(dir), 1);
  EXPECT_TRUE(fs::exists(other));
  EXPECT_FALSE(fs::exists(mine));
}

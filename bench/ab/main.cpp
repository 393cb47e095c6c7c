// Driver of the in-process A/B comparison of two solver builds (scripts/solver_ab.sh builds it).
// This machine changes speed from one process to the next by up to 1.4×, so comparing two
// benchmark binaries takes many alternating runs and still disagrees between series; here both
// builds run in one process on the same problems, alternating problem by problem (cached) or
// block by block (from memory), which keeps the ratio within about ±1 % between runs.
//
//   ab_main LABEL_A LABEL_B [cached_passes] [memory_passes]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ab/ab.hpp"
#include "qp_family.hpp"

extern "C" AbVariant ab_variant_A();
extern "C" AbVariant ab_variant_B();

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Side {
  AbVariant api;
  void* state;
  std::vector<double> us, factorize_us;
  long iterations = 0, solves = 0, not_optimal = 0;
  void step(int k, int ratio, bool warm, bool record) {
    const AbStep s = api.step(state, k, ratio, warm);
    if (!record) return;
    us.push_back(s.total_us);
    if (s.factorize_us > 0) factorize_us.push_back(s.factorize_us);
    iterations += s.iterations;
    ++solves;
    not_optimal += !s.optimal;
  }
};

struct Row {
  std::string what;
  double a, b, ratio, iters_a, iters_b, fact_a, fact_b;
  long not_optimal_a, not_optimal_b;
};

Side open_side(AbVariant api, const std::vector<AbProblem>* problems) { return Side{api, api.open(problems), {}, {}}; }

// One row of the table: medians of both sides, with the B/A ratio as each mode defines it.
Row summary(const char* what, const Side& a, const Side& b, double ratio) {
  return {what, median(a.us), median(b.us), ratio, double(a.iterations) / a.solves, double(b.iterations) / b.solves,
          median(a.factorize_us), median(b.factorize_us), a.not_optimal, b.not_optimal};
}

// The first `count` problems, cycled `passes` times (the first pass warms up and is not recorded);
// A and B alternate problem by problem, which of them goes first alternating too.
Row cached(const std::vector<AbProblem>& problems, int count, int passes, int ratio, bool warm, const char* what) {
  Side a = open_side(ab_variant_A(), &problems), b = open_side(ab_variant_B(), &problems);
  for (int pass = 0; pass < passes; ++pass)
    for (int k = 0; k < count; ++k) {
      const bool a_first = (pass + k) % 2 == 0;
      (a_first ? a : b).step(k, ratio, warm, pass > 0);
      (a_first ? b : a).step(k, ratio, warm, pass > 0);
    }
  return summary(what, a, b, median(b.us) / median(a.us));
}

// As cached, over all problems in order, with `evict_bytes` of other memory written before every
// solve (as the simulator and the model do between two control periods in the closed loop).
Row evicted(const std::vector<AbProblem>& problems, std::size_t evict_bytes, int passes, int ratio, bool warm,
            const char* what) {
  Side a = open_side(ab_variant_A(), &problems), b = open_side(ab_variant_B(), &problems);
  std::vector<double> other(evict_bytes / sizeof(double), 1.0);
  auto evict = [&] {
    for (std::size_t i = 0; i < other.size(); i += 8) other[i] += 1.0;  // one write per cache line
  };
  const int count = static_cast<int>(problems.size());
  for (int pass = 0; pass < passes; ++pass)
    for (int k = 0; k < count; ++k) {
      const bool a_first = (pass + k) % 2 == 0;
      evict();
      (a_first ? a : b).step(k, ratio, warm, pass > 0);
      evict();
      (a_first ? b : a).step(k, ratio, warm, pass > 0);
    }
  volatile double sink = other[0];
  (void)sink;
  return summary(what, a, b, median(b.us) / median(a.us));
}

// All problems (more than the caches hold) in blocks of `block`: A solves a block, then B the same
// block (the order alternating per pass); the ratio is the median of the per-block ratios.
Row memory(const std::vector<AbProblem>& problems, int block, int passes, int ratio, bool warm, const char* what) {
  Side a = open_side(ab_variant_A(), &problems), b = open_side(ab_variant_B(), &problems);
  std::vector<double> ratios;
  const int count = static_cast<int>(problems.size());
  for (int pass = 0; pass < passes; ++pass)
    for (int k0 = 0; k0 < count; k0 += block) {
      const int k1 = std::min(count, k0 + block);
      const std::size_t na = a.us.size(), nb = b.us.size();
      for (int o = 0; o < 2; ++o) {
        Side& s = (o == 0) == (pass % 2 == 0) ? a : b;
        for (int k = k0; k < k1; ++k) s.step(k, ratio, warm, pass > 0);
      }
      if (pass > 0)
        ratios.push_back(median(std::vector<double>(b.us.begin() + long(nb), b.us.end())) /
                         median(std::vector<double>(a.us.begin() + long(na), a.us.end())));
    }
  return summary(what, a, b, median(ratios));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s LABEL_A LABEL_B [cached_passes (30)] [memory_passes (6)]\n", argv[0]);
    return 2;
  }
  const int cached_passes = argc > 3 ? std::atoi(argv[3]) : 30;
  const int memory_passes = argc > 4 ? std::atoi(argv[4]) : 6;
  if (cached_passes < 2 || memory_passes < 2) {
    std::fprintf(stderr, "%s: at least 2 passes each (the first one is not recorded)\n", argv[0]);
    return 2;
  }
  std::vector<AbProblem> problems;
  for (const frugal::qp::Problem& p : frugal::bench::QpFamily().sequence(1000))
    problems.push_back({p.G, p.C, p.a, p.l, p.u, p.xl, p.xu});

  std::vector<Row> rows;
  rows.push_back(cached(problems, 100, cached_passes, 1, false, "cold, 100 cached problems"));
  rows.push_back(memory(problems, 500, memory_passes, 1, false, "cold, 1000 from memory"));
  rows.push_back(cached(problems, 100, cached_passes, 5, true, "warm + frozen R = 5, cached"));
  rows.push_back(memory(problems, 500, memory_passes, 5, true, "warm + frozen R = 5, from memory"));
  rows.push_back(memory(problems, 500, memory_passes, 5, false, "cold + frozen R = 5, from memory"));
  rows.push_back(evicted(problems, std::size_t(8) << 20, 2, 20, true, "warm + frozen R = 20, 8 MiB evicted"));
  // The family for robots of 44, 47 and 50 joints: sizes that are not multiples of 8 (n = 74, 77) and
  // the next one that is (80), against the n³ scaling from the first row.
  for (const int joints : {44, 47, 50}) {
    std::vector<AbProblem> sized;
    for (const frugal::qp::Problem& p : frugal::bench::QpFamily(20240613, {}, joints).sequence(100))
      sized.push_back({p.G, p.C, p.a, p.l, p.u, p.xl, p.xu});
    const std::string what = "cold, n = " + std::to_string(30 + joints) + ", 100 cached";
    rows.push_back(cached(sized, 100, cached_passes, 1, false, what.c_str()));
  }

  std::printf("A = %s, B = %s; bench/qp_family.hpp (n = 72, m = 92 unless a row says n); medians per solve, "
              "factorize included\n",
              argv[1], argv[2]);
  std::printf("%-34s %9s %9s %7s %11s %11s %15s\n", "", "A µs", "B µs", "B/A", "factorize A", "factorize B",
              "iterations A/B");
  for (const Row& r : rows)
    std::printf("%-34s %9.2f %9.2f %7.3f %11.2f %11.2f %7.1f / %.1f\n", r.what.c_str(), r.a, r.b, r.ratio, r.fact_a,
                r.fact_b, r.iters_a, r.iters_b);
  long not_optimal_a = 0, not_optimal_b = 0;
  for (const Row& r : rows) not_optimal_a += r.not_optimal_a, not_optimal_b += r.not_optimal_b;
  if (not_optimal_a + not_optimal_b > 0)
    std::printf("not optimal: A %ld, B %ld solves\n", not_optimal_a, not_optimal_b);
  return 0;
}

#!/usr/bin/python3
"""scripts/bench_ab.py reads bench_qp's median_us with its unit: a fake benchmark binary prints
what Google Benchmark prints for a median of 8010 µs (console "8.01k", JSON 8010)."""
import os
import stat
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import bench_ab  # noqa: E402

FAKE = r'''#!/bin/sh
for a in "$@"; do
  if [ "$a" = "--benchmark_format=json" ]; then
    cat <<'JSON'
{"context": {"executable": "fake"}, "benchmarks": [
 {"name": "Cold/iterations:10", "run_name": "Cold/iterations:10", "run_type": "iteration", "median_us": 8010.0},
 {"name": "WarmFrozen/R:5/iterations:10", "run_name": "WarmFrozen/R:5/iterations:10", "run_type": "iteration",
  "median_us": 4.5},
 {"name": "Cold/iterations:10_median", "run_name": "Cold/iterations:10", "run_type": "aggregate", "median_us": 1.0}]}
JSON
    exit 0
  fi
done
echo "Cold/iterations:10            8010 us   8010 us   10 median_us=8.01k"
echo "WarmFrozen/R:5/iterations:10   4.5 us    4.5 us   10 median_us=4.5"
'''


class BenchAbUnits(unittest.TestCase):
    def test_thousands_are_not_read_as_units(self):
        with tempfile.TemporaryDirectory() as d:
            fake = os.path.join(d, "bench_qp")
            with open(fake, "w") as f:
                f.write(FAKE)
            os.chmod(fake, os.stat(fake).st_mode | stat.S_IXUSR)
            medians = bench_ab.run(fake, "Cold|WarmFrozen")
        self.assertEqual(medians, {"Cold": 8010.0, "WarmFrozen/R:5": 4.5})


if __name__ == "__main__":
    unittest.main()

#!/usr/bin/env python3
"""The cost of `--max-ms` (issue 26, item 7): a tuning run with the bound against the
same run without it, same seed, one thread, in CPU time (user + system of the child, so
a busy machine's waiting is not counted), the runs interleaved, the median of N each.

    cargo build --release -p tuner-host
    python3 scripts/margins_cost.py [N] [--max-ms X]

Prints one row per plant: CPU ms without and with the bound and their ratio. The
figures are in docs/performance.md.
"""

import os
import resource
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TUNER = os.path.join(ROOT, "target", "release", "tuner-host")


def cpu_ms(args, cwd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([TUNER, *args], cwd=cwd, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return 1e3 * ((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))


def main():
    argv = sys.argv[1:]
    max_ms = "1.6"
    if "--max-ms" in argv:
        i = argv.index("--max-ms")
        max_ms = argv[i + 1]
        del argv[i:i + 2]
    n = int(argv[0]) if argv else 15
    if not os.access(TUNER, os.X_OK):
        sys.exit("margins_cost.py: build first: cargo build --release -p tuner-host")
    print(f"| plant (experiment 3, seed 1, 1 thread) | CPU without | CPU with --max-ms {max_ms} | ratio |")
    print("|---|---:|---:|---:|")
    for plant in ["fopdt", "sopdt", "husky"]:
        base = ["--plant", plant, "--experiment", "3", "--seed", "1", "--threads", "1",
                "--out", "out", "-q"]
        without, with_bound = [], []
        with tempfile.TemporaryDirectory() as cwd:
            for _ in range(n):
                without.append(cpu_ms(base, cwd))
                with_bound.append(cpu_ms(base + ["--max-ms", max_ms], cwd))
        a, b = statistics.median(without), statistics.median(with_bound)
        print(f"| {plant} | {a:.1f} ms | {b:.1f} ms | {b / a:.2f}× |")


if __name__ == "__main__":
    main()

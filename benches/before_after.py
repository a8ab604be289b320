#!/usr/bin/env python3
"""Times two (or more) tuner-host binaries on compare.py's tuner work, interleaved.

    python3 benches/before_after.py N BINARY...

For each binary and work (experiment 3 on `fopdt`, population 2000 x 10 on `fopdt`,
experiment 3 on `husky` on 1 and 2 threads): one warm-up run, then N runs, the binaries
taking turns so that a change of load hits them alike. Prints the least CPU time (user +
system) and the least and median wall time. Build the "before" binary from another
checkout (e.g. `git worktree add` of main, `cargo build --release -p tuner-host`).
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

WORKS = [
    ("fopdt exp3", "fopdt", 1, []),
    ("fopdt 2000x10", "fopdt", 1, ["--population", "2000", "--generations", "10"]),
    ("husky exp3 1t", "husky", 1, []),
    ("husky exp3 2t", "husky", 2, []),
]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    n, binaries = int(sys.argv[1]), sys.argv[2:]
    out = tempfile.mkdtemp(prefix="evopid-before-after-")
    times = {}
    for i in range(n + 1):
        for binary in binaries:
            for name, plant, threads, extra in WORKS:
                cmd = [binary, "--experiment", "3", "--plant", plant, "--seed", "1",
                       "--threads", str(threads), "--quiet", "--out", out, *extra]
                start = time.perf_counter()
                child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                                         stderr=subprocess.DEVNULL)
                _, status, usage = os.wait4(child.pid, 0)
                wall = time.perf_counter() - start
                if status != 0:
                    sys.exit(f"{' '.join(cmd)}: exit status {status}")
                if i > 0:
                    cpu = usage.ru_utime + usage.ru_stime
                    times.setdefault((name, binary), []).append((cpu, wall))
    print(f"load average (1 min) {os.getloadavg()[0]:.2f}; {os.cpu_count()} CPUs")
    for (name, binary), runs in sorted(times.items()):
        cpu = min(c for c, _ in runs)
        walls = [w for _, w in runs]
        print(f"{name:14s} {binary}: cpu_min {cpu * 1000:7.1f} ms  wall_min "
              f"{min(walls) * 1000:7.1f} ms  wall_median {statistics.median(walls) * 1000:7.1f} ms")


if __name__ == "__main__":
    main()

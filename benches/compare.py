#!/usr/bin/env python3
"""Times tuner-host against its Python peers on the same work and prints the ratio table.

Every figure is the median wall time of whole processes (start-up, imports and, for the
tuner, its output files included), run one after another, one thread unless said.

    python3 benches/compare.py [--repeat N] [--with-plain-2000] [--cpu]

Builds the tuner first (`cargo build --release -p tuner-host`). The load average is
printed with the table: on a shared machine, figures taken above a load of ~1.5 are only
indicative.
"""
import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCHES = os.path.join(ROOT, "benches")


def target_dir():
    """Where cargo puts this workspace's builds (CARGO_TARGET_DIR, a config file, or
    target/): cargo says, so no path is assumed."""
    import json
    meta = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"],
                          cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return json.loads(meta)["target_directory"]


TUNER = os.path.join(target_dir(), "release", "tuner-host")


CPU = False


def wall_s(cmd, repeat):
    """Median wall time of `repeat` runs of `cmd` (one warm-up run first); with `--cpu`,
    the least CPU time (user + system) of the runs instead."""
    times = []
    for i in range(repeat + 1):
        start = time.perf_counter()
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if i > 0:
            times.append(cpu if CPU else time.perf_counter() - start)
    return min(times) if CPU else statistics.median(times)


def tuner(out, plant, threads, extra=()):
    return [TUNER, "--experiment", "3", "--plant", plant, "--seed", "1", "--threads",
            str(threads), "--quiet", "--out", out, *extra]


def peer(name, extra=()):
    return [sys.executable, os.path.join(BENCHES, name), "--seed", "1", *extra]


def fmt_s(s):
    return f"{s * 1000:.1f} ms" if s < 1 else f"{s:.2f} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per figure (default 5; their median, or their least with --cpu)")
    ap.add_argument("--with-plain-2000", action="store_true",
                    help="also time plain Python at 2000 x 10 (about 10x experiment 3)")
    ap.add_argument("--no-build", action="store_true",
                    help="time the release binary as it is (skip `cargo build --release`)")
    ap.add_argument("--cpu", action="store_true",
                    help="least CPU time of the runs instead of the median wall time: "
                         "on a loaded machine, the better estimate of one thread's quiet "
                         "wall time (meaningless for the 2-thread speed-up)")
    args = ap.parse_args()
    global CPU
    CPU = args.cpu
    if not args.no_build:
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "tuner-host"], cwd=ROOT,
                       check=True)
    load_before = os.getloadavg()[0]
    out = tempfile.mkdtemp(prefix="evopid-bench-")
    big = ("--population", "2000", "--generations", "10")
    n = args.repeat
    try:
        rows = []
        t = wall_s(tuner(out, "fopdt", 1), n)
        plain = wall_s(peer("ep_plain.py"), n)
        numpy = wall_s(peer("ep_numpy.py"), n)
        rows.append(("experiment 3 on `fopdt` (20 × 100)", t, plain, numpy))
        t_big = wall_s(tuner(out, "fopdt", 1, big), n)
        plain_big = wall_s(peer("ep_plain.py", big), n) if args.with_plain_2000 else None
        numpy_big = wall_s(peer("ep_numpy.py", big), n)
        rows.append(("population 2000 × 10 on `fopdt`", t_big, plain_big, numpy_big))
        husky1 = wall_s(tuner(out, "husky", 1), n)
        husky2 = wall_s(tuner(out, "husky", 2), n)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    load_after = os.getloadavg()[0]

    what = "least CPU time of %d" % n if CPU else "median wall time of %d" % n
    print("| work (one thread, whole process, %s) | tuner-host | plain Python | "
          "numpy (population as one array) | × plain | × numpy |" % what)
    print("|---|---:|---:|---:|---:|---:|")
    for name, t, p, q in rows:
        print(f"| {name} | {fmt_s(t)} | {fmt_s(p) if p else '—'} | {fmt_s(q)} | "
              f"{f'{p / t:.0f}×' if p else '—'} | {q / t:.1f}× |")
    print()
    # CPU time adds the two threads' time: its ratio is no speed-up.
    last = "CPU 1 thread / CPU 2 threads (not a speed-up)" if CPU else "speed-up"
    print(f"| husky, experiment 3 | 1 thread | 2 threads | {last} |")
    print("|---|---:|---:|---:|")
    print(f"| tuner-host, whole process | {fmt_s(husky1)} | {fmt_s(husky2)} | "
          f"{husky1 / husky2:.2f}× |")
    print()
    print(f"load average (1 min) {load_before:.2f} before, {load_after:.2f} after; "
          f"{os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()

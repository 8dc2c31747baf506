#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Whole-process timings of the kiip tool on the 240 Hz take of docs/performance.md.

usage: /usr/bin/python3 bench/whole_process.py [--kiip BIN] [--baseline BIN] [--runs N]
           [--work DIR] [--reference] [--only info,solve,...]

Generates the take once (kiip synth --rate 240 --gym 20 --performance 40 --noise 0.5
--dropout 0.02) in DIR (default /tmp/kiip_whole_process; never the repository), then runs
each command N times (default 15) after 2 warm-up runs (so the file is in the page cache)
and prints, per command, min and median of the wall time and of the CPU time (user + sys,
from wait4's rusage) over the runs. With --baseline, the two binaries run alternately
(A, B, A, B, ...) so that both see the same machine. The load average is printed before
and after: on a shared machine the wall time follows the load, the CPU time much less.
With --reference, bench/reference_solve.py (numpy) runs 3 times --vectorised, and with
--reference-loop once more in its plain-loop form (minutes); its compute time is printed.
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def run_once(argv, cwd):
    start = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        os.chdir(cwd)
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        try:
            os.execv(argv[0], argv)
        finally:
            os._exit(127)
    _, status, usage = os.wait4(pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("failed: %s" % " ".join(argv))
    return wall, usage.ru_utime + usage.ru_stime


def load():
    return " ".join(open("/proc/loadavg").read().split()[:3])


def fmt(name, samples):
    wall = sorted(s[0] for s in samples)
    cpu = sorted(s[1] for s in samples)
    return ("%-34s wall min %8.1f ms  median %8.1f ms | cpu min %8.1f ms  median %8.1f ms  (%d runs)"
            % (name, 1e3 * wall[0], 1e3 * statistics.median(wall), 1e3 * cpu[0],
               1e3 * statistics.median(cpu), len(samples)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--kiip", default="build/release/bin/kiip")
    ap.add_argument("--baseline")
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--work", default="/tmp/kiip_whole_process")
    ap.add_argument("--reference", action="store_true")
    ap.add_argument("--reference-loop", action="store_true")
    ap.add_argument("--only", default="")
    args = ap.parse_args()
    kiip = os.path.abspath(args.kiip)
    binaries = [("", kiip)] + ([("base ", os.path.abspath(args.baseline))] if args.baseline else [])
    work = args.work
    os.makedirs(work, exist_ok=True)
    if not os.path.exists(os.path.join(work, "take240.c3d")):
        subprocess.run([kiip, "synth", "take240.c3d", "--markerset", "take240.markers", "--rate", "240",
                        "--gym", "20", "--performance", "40", "--noise", "0.5", "--dropout", "0.02"],
                       cwd=work, check=True, stdout=subprocess.DEVNULL)
    subprocess.run([kiip, "solve", "take240.c3d", "--markerset", "take240.markers", "--gym", "0:20",
                    "--save-calibration", "take240.kcal"], cwd=work, check=True, stdout=subprocess.DEVNULL)
    for i in (1, 2):  # the batch's takes: copies of the take
        target = os.path.join(work, "batch%d.c3d" % i)
        if not os.path.exists(target):
            os.link(os.path.join(work, "take240.c3d"), target)
    solve = ["solve", "take240.c3d", "--markerset", "take240.markers"]
    commands = {
        "info": ["info", "take240.c3d"],
        "solve --gym, joints + bvh": solve + ["--gym", "0:20", "--joints", "j.csv", "--bvh", "j.bvh"],
        "solve --gym, no output": solve + ["--gym", "0:20"],
        "solve --load, joints + bvh": solve + ["--load-calibration", "take240.kcal", "--joints", "j.csv",
                                               "--bvh", "j.bvh"],
        "solve --load, 2 takes one by one": None,
        "solve --load, 2 takes --out-dir": ["solve", "batch1.c3d", "batch2.c3d", "--markerset",
                                            "take240.markers", "--load-calibration", "take240.kcal",
                                            "--out-dir", "out"],
    }
    only = [o for o in args.only.split(",") if o]
    cpu = open("/proc/cpuinfo").read()
    model = next(l.split(":", 1)[1].strip() for l in cpu.splitlines() if l.startswith("model name"))
    print("cpu: %s, %d cores; take %d bytes; load average before: %s"
          % (model, os.cpu_count(), os.path.getsize(os.path.join(work, "take240.c3d")), load()))
    for name, argv in commands.items():
        if only and not any(o in name for o in only):
            continue
        samples = {label: [] for label, _ in binaries}
        for k in range(2 + args.runs):
            for label, binary in binaries:
                if argv is None:  # the two takes one after the other, as a shell loop would
                    w1, c1 = run_once([binary] + solve[:1] + ["batch1.c3d"] + solve[2:] +
                                      ["--load-calibration", "take240.kcal", "--joints", "b1.csv",
                                       "--bvh", "b1.bvh"], work)
                    w2, c2 = run_once([binary] + solve[:1] + ["batch2.c3d"] + solve[2:] +
                                      ["--load-calibration", "take240.kcal", "--joints", "b2.csv",
                                       "--bvh", "b2.bvh"], work)
                    sample = (w1 + w2, c1 + c2)
                else:
                    if label and "--out-dir" in argv:
                        continue  # the baseline has no batch mode
                    sample = run_once([binary] + argv, work)
                if k >= 2:
                    samples[label].append(sample)
        for label, _ in binaries:
            if samples[label]:
                print(fmt(label + name, samples[label]))
    print("load average after kiip: %s" % load())
    if args.reference:
        for variant in ([["--vectorised"]] * 3) + ([[]] if args.reference_loop else []):
            for _ in range(1):
                out = subprocess.run([sys.executable, os.path.join(HERE, "reference_solve.py"), "take240.c3d",
                                      "take240.markers", "--gym", "0:20"] + variant,
                                     cwd=work, check=True, capture_output=True, text=True).stdout
                print("reference: " + next(l for l in out.splitlines() if l.startswith("compute")))
        print("load average after the reference: %s" % load())


if __name__ == "__main__":
    main()

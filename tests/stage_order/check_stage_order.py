#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks that Kiip's headers depend one way only: a header may include headers of its own
stage or of earlier stages in STAGE_ORDER, never of a later one. Fails naming the file and
line of every include that breaks the order, names a stage the order does not know, or
names a kiip header that does not exist.

    python3 tests/stage_order/check_stage_order.py include/kiip

The argument is the folder that holds config.hpp, core/, ... (include/kiip). Standard
library only."""

import re
import sys
from pathlib import Path

# Earlier stages first. A folder under include/kiip is a stage; so are the files at its top
# (TOP_FILES). The order is the one the headers already follow: every include goes to the
# left. Readers of files (io) come before the retargeter, which reads characters from BVH.
STAGE_ORDER = [
    "core",         # types, markers, qualities, status: includes nothing of Kiip's
    "config",       # config.hpp, version.hpp
    "log",
    "topology",
    "rotation",
    "convention",
    "fit",          # the limb fits shared by calibration and the solve
    "analysis",     # the information limit of a per-frame solve (marker-set design, accuracy)
    "calibration",
    "solve",
    "filter",       # causal filters of the solved pose
    "io",           # file formats and readers
    "retarget",
    "runtime",      # triple buffer, async runner
    "stream",       # live protocol encoders (OSC, VMC, Foxglove): below the pipeline, used by the tool
    "pipeline",     # Kiip<> (pipeline.hpp and pipeline/)
    "synth",        # the synthetic actor, a reader of its own, above the pipeline
    "umbrella",     # kiip.hpp: everything
    "testing",      # conformance suites for user policies: above everything they check
]
TOP_FILES = {
    "config.hpp": "config",
    "version.hpp": "config",
    "pipeline.hpp": "pipeline",
    "kiip.hpp": "umbrella",
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](kiip/[^>"]+)[>"]')


def stage_of(relative):
    """The stage of a path relative to the folder above kiip/ ("kiip/solve/solver.hpp")."""
    parts = Path(relative).parts[1:]
    if len(parts) == 1:
        return TOP_FILES.get(parts[0])
    return parts[0]


def check(kiip_dir):
    kiip_dir = Path(kiip_dir)
    root = kiip_dir.parent
    rank = {stage: i for i, stage in enumerate(STAGE_ORDER)}
    headers = sorted(p for p in kiip_dir.rglob("*") if p.suffix in (".hpp", ".hxx"))
    problems = []
    includes = 0
    for header in headers:
        relative = header.relative_to(root).as_posix()
        own = stage_of(relative)
        if own not in rank:
            problems.append(f"{relative}:1: stage '{own}' is not in STAGE_ORDER of {__file__}")
            continue
        for number, line in enumerate(header.read_text(encoding="utf-8").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            includes += 1
            target = match.group(1)
            other = stage_of(target)
            where = f"{relative}:{number}"
            if not (root / target).is_file():
                problems.append(f"{where}: includes {target}, which does not exist")
            elif other not in rank:
                problems.append(f"{where}: includes {target} of stage '{other}', which is not "
                                f"in STAGE_ORDER")
            elif rank[other] > rank[own]:
                problems.append(f"{where}: stage '{own}' includes {target} of the later stage "
                                f"'{other}' (order: {' < '.join(STAGE_ORDER)})")
    return headers, includes, problems


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    headers, includes, problems = check(argv[1])
    if not headers:
        print(f"stage order: no headers under {argv[1]}", file=sys.stderr)
        return 1
    for problem in problems:
        print(problem, file=sys.stderr)
    if problems:
        print(f"stage order: {len(problems)} include(s) break the order", file=sys.stderr)
        return 1
    print(f"stage order: {len(headers)} headers, {includes} kiip includes, all in order")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

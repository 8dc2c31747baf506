#!/usr/bin/env python3
"""Compiles every translation unit of a configured CMake build with -fsyntax-only.

CI's clang -Werror check: clang's warnings come from its front end, so a syntax-only pass
over the compile database reports the same warnings as a full clang build at about a sixth
of the cost (measured on tests/unit/retarget/retarget_test.cpp: 23 s against 139 s for the
-O1 -g ASan object). The units of the targets the ci-asan build preset compiles are left out:
that build compiles them fully with the same clang and -Werror, so its warnings are these.
Usage: clang_warnings.py BUILD_DIR [JOBS]
"""
import json
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path


def syntax_only(command: str) -> list[str]:
    """The compile command with its output dropped and -fsyntax-only added."""
    args = shlex.split(command)
    out = []
    skip = False
    for arg in args:
        if skip:
            skip = False
            continue
        if arg in ("-o", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if arg in ("-c", "-MD", "-MMD"):
            continue
        out.append(arg)
    return out[:1] + ["-fsyntax-only"] + out[1:]


def output_of(entry) -> str:
    """The object file a compile database entry writes (CMake 3.25 has no "output" key)."""
    args = shlex.split(entry["command"])
    return args[args.index("-o") + 1] if "-o" in args else ""


def asan_targets() -> list[str]:
    """The targets CMakePresets.json's ci-asan build preset compiles with clang -Werror."""
    presets = json.loads((Path(__file__).resolve().parent.parent / "CMakePresets.json").read_text())
    for preset in presets["buildPresets"]:
        if preset["name"] == "ci-asan":
            return preset.get("targets", [])
    return []


def main() -> int:
    build = Path(sys.argv[1])
    jobs = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    # The compile-fail cases (tests/compile_fail) fail by design; ctest checks their messages.
    entries = [e for e in json.loads((build / "compile_commands.json").read_text())
               if "/tests/compile_fail/" not in e["file"]]
    compiled_by_asan = tuple(f"CMakeFiles/{t}.dir/" for t in asan_targets())
    skipped = [e for e in entries if any(t in output_of(e) for t in compiled_by_asan)]
    entries = [e for e in entries if e not in skipped]

    def run(entry):
        result = subprocess.run(syntax_only(entry["command"]), cwd=entry["directory"],
                                capture_output=True, text=True)
        return entry["file"], result.returncode, result.stdout + result.stderr

    failed = 0
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for file, code, output in pool.map(run, entries):
            if code != 0 or output.strip():
                failed += 1
                print(f"--- {file}\n{output}", end="", flush=True)
    print(f"clang -fsyntax-only -Werror: {len(entries) - failed} of {len(entries)} "
          f"translation units clean ({len(skipped)} left to the ci-asan build)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

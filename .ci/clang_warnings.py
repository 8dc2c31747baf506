#!/usr/bin/env python3
"""Compiles every translation unit of a configured CMake build with -fsyntax-only.

CI's clang -Werror check: clang's warnings come from its front end, so a syntax-only pass
over the compile database reports the same warnings as a full clang build at about a sixth
of the cost (measured on tests/unit/retarget/retarget_test.cpp: 23 s against 139 s for the
-O1 -g ASan object). Usage: clang_warnings.py BUILD_DIR [JOBS]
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


def main() -> int:
    build = Path(sys.argv[1])
    jobs = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    # The compile-fail cases (tests/compile_fail) fail by design; ctest checks their messages.
    entries = [e for e in json.loads((build / "compile_commands.json").read_text())
               if "/tests/compile_fail/" not in e["file"]]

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
          f"translation units clean")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Prints the build targets a CI stage needs: every executable in bin/ (the services, the CLI and the
test tools the integration tests spawn) and the binaries of the tests CTest selects with ARGS.

Usage: deploy/ci-targets.py BUILD_DIR [--tests-only] [ctest selection args, e.g. -L unit -LE heavy]
--tests-only: not bin/, only the tests' binaries (and what their CMake makes them depend on), for a
stage that names the few executables it needs beside them (deploy/test.sh's tsan stage).
One target per line.
"""
import json
import os
import re
import subprocess
import sys


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    build, selection = sys.argv[1], sys.argv[2:]
    tests_only = "--tests-only" in selection
    selection = [a for a in selection if a != "--tests-only"]
    targets = []
    ninja = subprocess.run(["ninja", "-C", build, "-t", "targets", "all"], capture_output=True, text=True, check=True)
    outputs = set()
    for line in ninja.stdout.splitlines():
        out = line.split(":", 1)[0]
        outputs.add(out)
        if not tests_only and out.startswith("bin/") and "/" not in out[4:] and not out.endswith((".o", ".a")):
            targets.append(out)
    # A test of add_test(NAME n COMMAND binary ...) (one CTest entry per case of a binary): its
    # program as the CTestTestfile.cmake files declare it.
    declared = {}
    for folder, _, files in os.walk(build):
        if "CTestTestfile.cmake" in files:
            with open(os.path.join(folder, "CTestTestfile.cmake"), encoding="utf-8") as f:
                for m in re.finditer(r'^add_test\(\[=\[([^]]+)\]=\] "([^"]+)"', f.read(), re.M):
                    declared[m.group(1)] = m.group(2)
    show = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1", *selection],
                          capture_output=True, text=True, check=True)
    for test in json.loads(show.stdout).get("tests", []):
        # Before the build CTest cannot resolve a command (it shows none): a test registered by
        # swarmtrack_add_test is its binary's name, tests/NAME.
        cmd = test.get("command") or []
        if not cmd and test.get("name") in declared:
            cmd = [declared[test["name"]]]
        if cmd:
            path = os.path.relpath(cmd[0], os.path.abspath(build))
            if path.startswith(".."):
                continue  # a system program (bash, node): nothing of ours to build for it
        else:
            path = "tests/" + test.get("name", "")
        if path not in outputs:
            print(f"ci-targets: no build target for test {test.get('name')} ({path})", file=sys.stderr)
            return 1
        targets.append(path)
    seen = set()
    for t in targets:
        if t not in seen:
            seen.add(t)
            print(t)
    return 0


if __name__ == "__main__":
    sys.exit(main())

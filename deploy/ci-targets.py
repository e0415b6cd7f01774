#!/usr/bin/env python3
"""Prints the build targets a CI stage needs: every executable in bin/ (the services, the CLI and the
test tools the integration tests spawn) and the binaries of the tests CTest selects with ARGS.

Usage: deploy/ci-targets.py BUILD_DIR [ctest selection args, e.g. -L unit -LE heavy]
One target per line.
"""
import json
import os
import subprocess
import sys


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    build, selection = sys.argv[1], sys.argv[2:]
    targets = []
    ninja = subprocess.run(["ninja", "-C", build, "-t", "targets", "all"], capture_output=True, text=True, check=True)
    outputs = set()
    for line in ninja.stdout.splitlines():
        out = line.split(":", 1)[0]
        outputs.add(out)
        if out.startswith("bin/") and "/" not in out[4:] and not out.endswith((".o", ".a")):
            targets.append(out)
    show = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1", *selection],
                          capture_output=True, text=True, check=True)
    for test in json.loads(show.stdout).get("tests", []):
        # Before the build CTest cannot resolve a command (it shows none): a test registered by
        # swarmtrack_add_test is its binary's name, tests/NAME.
        cmd = test.get("command") or []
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

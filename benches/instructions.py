#!/usr/bin/env python3
"""Instructions per unit of work against Lua 5.4, counted by callgrind.

Wall time on a shared machine moves with its load; the instructions a
program executes do not. Each work below is a program of benches/lang/
run twice, large and small (the same text with its sizes changed), and
the figure is the large run's count minus the small one's, so that
start-up and the compiler cancel. rsx and Lua run the same work; the
bench prints the counts and the ratio, and fails (MISSED, exit 1) when a
ratio is over its goal or when the two print different things.

Needs valgrind (`apt-get install valgrind lua5.4`). `RSX_BIN=path` counts
that binary (a `--profile profiling` build, say) instead of building and
counting the release one.
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LANG = os.path.join(ROOT, "benches", "lang")
RSX = os.environ.get("RSX_BIN") or os.path.join(ROOT, "target", "release", "rsx")

# (work, program, edits for the large run, edits for the small one, goal
# for rsx / Lua); an edit is (text in the program, text in its place).
WORKS = [
    ("fib(30) - fib(25)", "fib", [("fib(32)", "fib(30)")], [("fib(32)", "fib(25)")], 1.4),
    ("630 000 closure calls", "closures", [], [("400000", "40000"), ("300000", "30000")], 1.4),
    ("join/split of 270 000 strings", "strings", [], [("300000", "30000")], 1.6),
]


def fail(msg):
    print(f"instructions bench: {msg}", file=sys.stderr)
    sys.exit(1)


def variant(path, edits, dest):
    with open(path) as f:
        text = f.read()
    for old, new in edits:
        if old not in text:
            fail(f"{path} has no {old!r} to change")
        text = text.replace(old, new)
    with open(dest, "w") as f:
        f.write(text)
    return dest


def count(cmd, d):
    """(instructions, stdout) of one run under callgrind."""
    out = os.path.join(d, "callgrind.out")
    p = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"] + cmd,
                       capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"`{' '.join(cmd)}` exited with {p.returncode}: {p.stderr.strip()[-500:]}")
    with open(out) as f:
        m = re.search(r"^summary: (\d+)", f.read(), re.M)
    if not m:
        fail(f"callgrind wrote no summary for `{' '.join(cmd)}`")
    return int(m.group(1)), p.stdout


def work(runner, ext, program, large, small, d):
    src = os.path.join(LANG, f"{program}.{ext}")
    big = variant(src, large, os.path.join(d, f"big.{ext}"))
    little = variant(src, small, os.path.join(d, f"small.{ext}"))
    b, out = count(runner + [big], d)
    s, _ = count(runner + [little], d)
    return b - s, out


def main():
    for tool in ["valgrind", "lua5.4"]:
        if not shutil.which(tool):
            fail(f"{tool} is needed (apt-get install valgrind lua5.4)")
    if not os.environ.get("RSX_BIN"):
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    missed = []
    print(f"{'work':<32} {'rsx':>8} {'lua5.4':>8} {'rsx/lua':>8} {'goal':>6}")
    with tempfile.TemporaryDirectory() as d:
        for name, program, large, small, goal in WORKS:
            r, rout = work([RSX, "run"], "rsx", program, large, small, d)
            lua, lout = work(["lua5.4"], "lua", program, large, small, d)
            if " ".join(rout.split()) != " ".join(lout.split()):
                fail(f"{program}: rsx printed {rout.strip()!r}, lua5.4 {lout.strip()!r}")
            ratio = r / lua
            mark = "" if ratio <= goal else "  MISSED"
            print(f"{name:<32} {r / 1e6:>7.0f}M {lua / 1e6:>7.0f}M {ratio:>7.2f}x {goal:>5.1f}x{mark}")
            if mark:
                missed.append(name)
    if missed:
        fail("MISSED: " + ", ".join(missed))


if __name__ == "__main__":
    main()

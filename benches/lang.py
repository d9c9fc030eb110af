#!/usr/bin/env python3
"""Language speed against the peers, in one run (benches/lang/).

Each program runs with rsx (release build), CPython 3 and Lua 5.4, and,
when they are installed, koto and rhai (`cargo install koto_cli`,
`cargo install rhai --features bin-features`) for the programs written for
them. Every run must exit 0 and every implementation must print the same
output, else the bench fails. Times are the median of 3 wall-clock runs;
the table shows the ratios rsx / peer (below 1: rsx is faster) and the
peak RSS of the sieve. The message loop runs against a local `rsx hub`
(the peers have no hub client, so it has only an rsx column).

The goals (the call-path work's): every program within 2x Lua 5.4's time
and faster than CPython, `rsx check` of 100 000 distinct lets under 1 s,
the sieve's peak RSS within 1.1x Lua's. A missed goal prints MISSED and
fails the bench (exit 1). Instructions, which a loaded machine does not
move: benches/instructions.py.
"""

import os
import shutil
import socket
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LANG = os.path.join(ROOT, "benches", "lang")
# RSX_BIN=path runs that binary (a `--profile profiling` build, say)
# instead of building and running the release one.
RSX = os.environ.get("RSX_BIN") or os.path.join(ROOT, "target", "release", "rsx")
PROGRAMS = ["fib", "loop", "sieve", "strmap", "qlearn", "strings", "closures", "strindex"]
RUNS = 3


def fail(msg):
    print(f"lang bench: {msg}", file=sys.stderr)
    sys.exit(1)


def run(cmd):
    """(seconds, stdout, peak RSS in KiB) of one run; fails on a non-zero exit."""
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        fail(f"`{' '.join(cmd)}` exited with {p.returncode}: {p.stderr.strip()[-500:]}")
    rss = int(p.stderr.strip().splitlines()[-1])
    return dt, p.stdout, rss


def measure(cmd):
    results = [run(cmd) for _ in range(RUNS)]
    outs = {r[1] for r in results}
    if len(outs) != 1:
        fail(f"`{' '.join(cmd)}` printed different things on different runs")
    return statistics.median(r[0] for r in results), results[0][1], max(r[2] for r in results)


def norm(s):
    return " ".join(s.split())


def peers():
    found = {"python3": ["python3"], "lua5.4": ["lua5.4"]}
    for name, cmd in [("koto", ["koto"]), ("rhai", ["rhai-run"])]:
        if shutil.which(cmd[0]):
            found[name] = cmd
    for name in ["python3", "lua5.4"]:
        if not shutil.which(found[name][0]):
            fail(f"{name} is needed (apt-get install lua5.4)")
    return found


EXT = {"python3": "py", "lua5.4": "lua", "koto": "koto", "rhai": "rhai"}


def msg_loop():
    """Seconds for 20 000 messages robot -> robot through a local hub."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    addr = f"127.0.0.1:{port}"
    hub = subprocess.Popen([RSX, "hub", "--listen", addr, "--robots", "R,S"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(200):
            try:
                socket.create_connection(("127.0.0.1", port), 0.1).close()
                break
            except OSError:
                time.sleep(0.02)
        times = []
        for _ in range(RUNS):
            t0 = time.perf_counter()
            r = subprocess.Popen([RSX, "run", "--hub", addr, "--robot", "R", os.path.join(LANG, "msg_recv.rsx")],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            snd = subprocess.run([RSX, "run", "--hub", addr, "--robot", "S", os.path.join(LANG, "msg_send.rsx")],
                                 capture_output=True, text=True)
            out, err = r.communicate(timeout=120)
            dt = time.perf_counter() - t0
            if r.returncode != 0 or snd.returncode != 0:
                fail(f"the message loop failed: {err.strip()} {snd.stderr.strip()}")
            if norm(out) != "20000 15000 5000":
                fail(f"the message loop printed {out!r}")
            times.append(dt)
        return statistics.median(times)
    finally:
        hub.kill()
        hub.wait()


def many_lets(n=100_000):
    """Seconds `rsx check` takes for a program of `n` distinct top-level `let`s
    (the front end must not be quadratic in the names of one block)."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "lets.rsx")
        with open(path, "w") as f:
            f.write("".join(f"let v{i} = {i}\n" for i in range(n)))
            f.write("print(v7)\n")
        return statistics.median(run([RSX, "check", path])[0] for _ in range(RUNS))


def main():
    if not os.environ.get("RSX_BIN"):
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    found = peers()
    names = list(found)
    head = f"{'program':<10} {'rsx':>8} " + " ".join(f"{n:>8}" for n in names)
    head += "   " + " ".join(f"{'/' + n:>9}" for n in names)
    print(head)
    missed = []
    for p in PROGRAMS:
        t, out, rss = measure([RSX, "run", os.path.join(LANG, p + ".rsx")])
        row = {}
        for n in names:
            path = os.path.join(LANG, f"{p}.{EXT[n]}")
            if not os.path.exists(path):
                continue
            pt, pout, prss = measure(found[n] + [path])
            if norm(pout) != norm(out):
                fail(f"{p}: rsx printed {out.strip()!r}, {n} {pout.strip()!r}")
            row[n] = (pt, prss)
        cells = " ".join(f"{row[n][0]:>7.3f}s" if n in row else f"{'-':>8}" for n in names)
        ratios = " ".join(f"{t / row[n][0]:>8.2f}x" if n in row else f"{'-':>9}" for n in names)
        print(f"{p:<10} {t:>7.3f}s {cells}   {ratios}")
        if t > 2.0 * row["lua5.4"][0]:
            missed.append(f"{p}: {t / row['lua5.4'][0]:.2f}x Lua 5.4's time (goal 2x)")
        if t >= row["python3"][0]:
            missed.append(f"{p}: {t / row['python3'][0]:.2f}x CPython's time (goal: faster)")
        if p == "sieve":
            peak = {"rsx": rss, **{n: row[n][1] for n in row}}
    lets = many_lets()
    print(f"check of 100 000 distinct lets: {lets:.3f}s")
    if lets >= 1.0:
        missed.append(f"check of 100 000 lets: {lets:.2f}s (goal: under 1 s)")
    m = msg_loop()
    print(f"{'msg':<10} {m:>7.3f}s " + " ".join(f"{'-':>8}" for _ in names))
    print("peak RSS of the sieve: " + ", ".join(f"{n} {kb / 1024:.0f} MiB" for n, kb in peak.items())
          + f" (rsx / lua5.4: {peak['rsx'] / peak['lua5.4']:.2f}x)")
    if peak["rsx"] > 1.1 * peak["lua5.4"]:
        missed.append(f"sieve peak RSS: {peak['rsx'] / peak['lua5.4']:.2f}x Lua's (goal 1.1x)")
    for m in missed:
        print(f"MISSED {m}")
    if missed:
        sys.exit(1)


if __name__ == "__main__":
    main()

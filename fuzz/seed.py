#!/usr/bin/env python3
"""Writes the seed corpora in fuzz/seeds/ from the project's own test data:
the golden cases, examples and stdlib (rsx programs), the Nexus wire
captures, hub frames, and the pod, world, scenario and Q-map files.
Run from fuzz/: python3 seed.py"""
import glob, json, os, re, shutil, struct

ROOT = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(ROOT)
SEEDS = os.path.join(ROOT, "seeds")

def fresh(kind):
    d = os.path.join(SEEDS, kind)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d

def write(d, name, data):
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)

# rsx programs: every golden case, example and stdlib module.
d = fresh("rsx")
for p in sorted(glob.glob(os.path.join(REPO, "tests/golden/**/*.rsx"), recursive=True)
                + glob.glob(os.path.join(REPO, "examples/**/*.rsx"), recursive=True)
                + glob.glob(os.path.join(REPO, "stdlib/*.rsx"))):
    rel = os.path.relpath(p, REPO).replace("/", "_")
    write(d, rel, open(p, "rb").read())

# Nexus: each capture's client lines and server lines, a few messages per
# seed; the first byte is where the target splits the input.
d = fresh("nexus")
line = re.compile(r"(C>S|S>C) \[\s*\d+\] (<msg.*)$")
for p in sorted(glob.glob(os.path.join(REPO, "tests/fixtures/nexus/*.trace"))):
    msgs = {"C>S": [], "S>C": []}
    for l in open(p, encoding="utf-8", errors="replace"):
        m = line.search(l.rstrip("\n"))
        if m:
            msgs[m.group(1)].append(m.group(2))
    base = os.path.basename(p).split(".")[0]
    for way, ms in msgs.items():
        seen = set()
        for i in range(0, len(ms), 4):
            chunk = "".join(ms[i:i + 4])
            tags = tuple(re.findall(r"<msg[^>]*><(\w+)", chunk))
            if tags in seen:
                continue
            seen.add(tags)
            data = chunk.encode()
            write(d, f"{base}_{way.replace('>', '')}_{i}", bytes([len(data) // 2 % 256]) + data)

# Hub frames: one of each kind, alone and in a stream.
d = fresh("hub")
frames = [
    {"type": "hello", "name": "A1"},
    {"type": "hello", "name": "A1", "token": "secret"},
    {"type": "welcome", "name": "A1", "robots": ["A1", "A2"]},
    {"type": "refused", "reason": "name taken"},
    {"type": "msg", "from": "A1", "to": "A2", "kind": "go", "data": {"n": 1, "l": [1.5, "x", None, True]}, "time": 1200},
    {"type": "msg", "from": "A1", "kind": "warning", "data": None, "time": 0},
    {"type": "offer", "tasks": {"mix": ["1:2:3"], "any": None}},
    {"type": "query", "robot": "A2"},
    {"type": "directory", "robot": "A2", "connected": True, "tasks": {"mix": None}},
    {"type": "presence", "robot": "A3", "joined": False},
    {"type": "heartbeat"},
    {"type": "error", "reason": "bad frame"},
    {"type": "bye"},
]
def frame(f):
    body = json.dumps(f).encode()
    return struct.pack(">I", len(body)) + body
for i, f in enumerate(frames):
    write(d, f"{i:02}_{f['type']}", frame(f))
write(d, "stream", b"".join(frame(f) for f in frames))
write(d, "truncated", frame(frames[4])[:20])
write(d, "oversized", struct.pack(">I", 64 * 1024 + 1) + b"{}")

# Loaders: the first byte picks pod (0), world (1), scenario (2), Q-map (3).
d = fresh("loaders")
for kind, pattern in [(0, "tests/golden/**/pod*.toml"), (1, "examples/arena.toml"),
                      (2, "**/scenario*.toml"), (2, "tests/golden/scenario/*.toml"),
                      (3, "tests/golden/qlearn/data/*.json")]:
    for p in sorted(glob.glob(os.path.join(REPO, pattern), recursive=True)):
        if "/target/" in p or "/fuzz/" in p:
            continue
        rel = os.path.relpath(p, REPO).replace("/", "_")
        write(d, f"{kind}_{rel}", bytes([kind]) + open(p, "rb").read())

# MQTT payloads: the first byte picks message (0), presence (1), roster (2),
# heartbeat (3), as the broker would deliver them.
d = fresh("mqtt")
mqtt = [
    (0, {"from": "A1", "to": "A2", "kind": "go", "data": {"n": 1, "l": [1.5, "x", None, True]}, "time": 1200, "id": "0123456789abcdef-0"}),
    (0, {"from": "A1", "kind": "position", "data": {"x": 0.25, "y": -3, "robot": "A1"}, "time": 0, "id": "s-7"}),
    (0, {"from": "A2", "kind": "task_start", "data": {"id": 3, "type": "mix", "robot": "B"}, "time": 5}),
    (0, {"from": "B", "kind": "task_complete", "data": {"id": 3, "robot": "B"}}),
    (0, {"from": "A1", "kind": "big", "data": 18446744073709551615, "time": -9223372036854775808, "id": None}),
    (1, {"robot": "R", "online": True, "session": "0123456789abcdef", "tasks": {"mix": ["1:2:3"], "any": None}}),
    (1, {"robot": "R", "online": False, "session": "0123456789abcdef", "tasks": {}, "reason": "connection lost"}),
    (1, {"robot": "R", "online": False}),
    (2, {"robots": ["A1", "A2", "B"], "hold_ms": 30000}),
    (2, {"robots": []}),
    (3, {"robot": "R", "session": "0123456789abcdef"}),
]
for i, (kind, m) in enumerate(mqtt):
    write(d, f"{i:02}_{kind}", bytes([kind]) + json.dumps(m).encode())
write(d, "presence_cleared", bytes([1]))
write(d, "message_not_a_map", bytes([0]) + b"[1, 2, 3]")
write(d, "message_truncated", bytes([0]) + json.dumps(mqtt[0][1]).encode()[:30])

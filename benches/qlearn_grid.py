#!/usr/bin/env python3
"""Pure-Python tabular Q-learning on the benchmark grid world.

The same world and the same algorithm as `benches/qlearn.rs` (the seed
paper's Q-learning, as `qlearn.train` runs it): a 50 x 50 grid with walls,
the goal in the bottom-right corner; every episode starts in a random free
cell and makes random moves (N, S, E, W into free cells), setting
Q(s, a) = R(s, a) + alpha * max Q(s', .) after each, until it reaches the
goal or has made max_steps moves. A move into the goal is worth 100, the
goal has a self-loop worth 100, every other move 0.

Prints one JSON line: {"updates": N, "seconds": S, "updates_per_second": U, ...}
with the mean and variance of the moves per episode. Standard library only;
written for speed within plain Python (lists, bound locals, random.random).

`--replay FILE` trains with the random numbers in FILE (floats in [0, 1),
32-bit little-endian) instead of its own generator, and prints the learned Q table (every
action's value, state by state): `cargo bench --bench qlearn` gives it the
draws rsx's training made, and the two tables must be the same.
"""

import argparse
import array
import json
import random
import sys
import time

SIZE = 50


def wall(r, c):
    """The benchmark's walls: broken vertical and horizontal lines."""
    return (c % 10 == 5 and r % 10 != 2) or (r % 10 == 7 and c % 10 != 2 and c % 10 != 8)


def grid_world(size=SIZE):
    """Free cells in row-major order, their moves, rewards, and the goal."""
    cells = [(r, c) for r in range(size) for c in range(size) if not wall(r, c)]
    index = {cell: i for i, cell in enumerate(cells)}
    goal = index[(size - 1, size - 1)]
    actions, rewards = [], []
    for (r, c) in cells:
        targets = []
        for (nr, nc) in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= nr < size and 0 <= nc < size and (nr, nc) in index:
                targets.append(index[(nr, nc)])
        if index[(r, c)] == goal:
            targets.append(goal)
        targets.sort()
        actions.append(targets)
        rewards.append([100.0 if t == goal else 0.0 for t in targets])
    return cells, actions, rewards, goal


def reaches_goal(actions, goal):
    """Whether every cell can reach the goal (the walls leave gaps)."""
    incoming = [[] for _ in actions]
    for s, targets in enumerate(actions):
        for t in targets:
            incoming[t].append(s)
    seen = {goal}
    todo = [goal]
    while todo:
        t = todo.pop()
        for s in incoming[t]:
            if s not in seen:
                seen.add(s)
                todo.append(s)
    return len(seen) == len(actions)


def train(actions, rewards, goal, alpha, episodes, max_steps, rnd):
    q = [[0.0] * len(a) for a in actions]
    n = len(actions)
    updates = 0
    squares = 0
    for _ in range(episodes):
        s = int(rnd() * n)
        steps = 0
        while True:
            acts = actions[s]
            k = len(acts)
            if k == 0:
                break
            i = int(rnd() * k)
            t = acts[i]
            qt = q[t]
            q[s][i] = rewards[s][i] + alpha * (max(qt) if qt else 0.0)
            steps += 1
            s = t
            if s == goal or steps >= max_steps:
                break
        updates += steps
        squares += steps * steps
    return q, updates, squares


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20000)
    ap.add_argument("--max-steps", type=int, default=2500)
    ap.add_argument("--alpha", type=float, default=0.8)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--replay", metavar="FILE", help="train with the random numbers in FILE; print Q")
    args = ap.parse_args()
    cells, actions, rewards, goal = grid_world()
    assert reaches_goal(actions, goal), "the walls cut some cells off the goal"
    if args.replay:
        draws = array.array("f")
        with open(args.replay, "rb") as f:
            draws.frombytes(f.read())
        if sys.byteorder == "big":
            draws.byteswap()
        rnd = iter(draws).__next__
        q, updates, _ = train(actions, rewards, goal, args.alpha, args.episodes, args.max_steps, rnd)
        print(json.dumps({"updates": updates, "q": [v for row in q for v in row]}))
        return
    rnd = random.Random(args.seed).random
    start, cpu = time.perf_counter(), time.process_time()
    q, updates, squares = train(actions, rewards, goal, args.alpha, args.episodes, args.max_steps, rnd)
    seconds = time.perf_counter() - start
    cpu_seconds = time.process_time() - cpu
    mean = updates / args.episodes
    print(json.dumps({
        "steps_mean": mean,
        "steps_variance": squares / args.episodes - mean * mean,
        "impl": "python",
        "states": len(cells),
        "episodes": args.episodes,
        "updates": updates,
        "seconds": round(seconds, 4),
        "cpu_seconds": round(cpu_seconds, 4),
        "updates_per_second": round(updates / seconds),
        "q_max": max(max(row) for row in q if row),
    }))


if __name__ == "__main__":
    main()

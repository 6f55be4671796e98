"""Peak memory of the ROS node's map processing on the authors' lab map (2800 × 2000 cells).

Runs :class:`boir.ros.node.NodeCore` as a node does — the path-length fields solved in the
child process (:mod:`boir.ros.fieldsolver`), then loaded by the node — and prints the peak
resident memory of the node process and of the solver process, the peak of their sum (sampled
every 10 ms from /proc while both run), with the time it took, and, as
the baseline measured in the same run, the same map solved in one process the way the node did
before (:meth:`boir.geometry.fields.GoalFields.build` in the node itself).

Run: ``python benchmarks/bench_ros_memory.py [MAP.yaml GOALS.yaml]`` (default: the lab map and
scenario 1's goals in ../shared). It asserts nothing; each measurement runs in a fresh process.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SHARED = Path(__file__).resolve().parents[2] / "shared"
DEFAULT_MAP = SHARED / "maps" / "erl_test6.yaml"
DEFAULT_GOALS = SHARED / "erl" / "goals" / "scenario1.yaml"

_MEASURE = r"""
import json, os, resource, sys, threading, time
from pathlib import Path
from boir.io.goals import read_goals
from boir.io.mapfile import read_map
mode, map_yaml, goals_yaml = sys.argv[1:]
goals = tuple(read_goals(Path(goals_yaml)))
grid = read_map(map_yaml)
def rss_mb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            return next(int(l.split()[1]) for l in f if l.startswith("VmRSS:")) / 1024
    except (OSError, StopIteration):
        return 0.0
def children(pid):
    out = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            out += open(f"/proc/{pid}/task/{tid}/children").read().split()
        except OSError:
            pass
    return [int(c) for c in out]
together = [0.0]
done = threading.Event()
def sample():  # the node's and its solver's resident memory summed, every 10 ms
    me = os.getpid()
    while not done.wait(0.01):
        together[0] = max(together[0], rss_mb(me) + sum(rss_mb(c) for c in children(me)))
threading.Thread(target=sample, daemon=True).start()
start = time.perf_counter()
if mode == "node":
    from boir.ros.config import NodeConfig
    from boir.ros.node import NodeCore
    core = NodeCore(NodeConfig(goals=goals))
    core.set_grid(grid)
    ok = core.wait_for_map(600)
    core.close()
else:
    from boir.geometry.fields import GoalFields
    from boir.geometry.grid import CostmapParams
    GoalFields.build(grid, goals, CostmapParams())
    ok = True
took = time.perf_counter() - start
done.set()
mb = lambda who: resource.getrusage(who).ru_maxrss / 1024
print(json.dumps({"ok": ok, "s": took, "self_mb": mb(resource.RUSAGE_SELF),
                  "children_mb": mb(resource.RUSAGE_CHILDREN), "together_mb": together[0]}))
"""


def _measure(mode: str, map_yaml: Path, goals_yaml: Path) -> dict[str, float]:
    out = subprocess.run(
        [sys.executable, "-c", _MEASURE, mode, str(map_yaml), str(goals_yaml)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    result: dict[str, float] = json.loads(out.strip().splitlines()[-1])
    return result


def main(argv: list[str]) -> int:
    map_yaml, goals_yaml = (
        (Path(a) for a in argv) if len(argv) == 2 else (DEFAULT_MAP, DEFAULT_GOALS)
    )
    if not map_yaml.exists() or not goals_yaml.exists():
        print(f"skipped: {map_yaml} or {goals_yaml} not found")
        return 0
    base = _measure("in-process", map_yaml, goals_yaml)
    node = _measure("node", map_yaml, goals_yaml)
    print(f"map {map_yaml.name}, goals {goals_yaml.name}")
    print(
        f"baseline, fields solved in one process: {base['self_mb']:.0f} MB peak, {base['s']:.1f} s"
    )
    print(
        f"node: node process {node['self_mb']:.0f} MB peak "
        f"({node['self_mb'] / base['self_mb']:.2f} × baseline), solver process "
        f"{node['children_mb']:.0f} MB peak ({node['children_mb'] / base['self_mb']:.2f} ×), "
        f"{node['s']:.1f} s ({node['s'] / base['s']:.2f} ×); map ready: {node['ok']}"
    )
    print(
        f"node and solver process together, peak of their summed RSS (sampled every 10 ms; "
        f"target ≤ 600): {node['together_mb']:.0f} MB; sum of the two peaks "
        f"{node['self_mb'] + node['children_mb']:.0f} MB"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

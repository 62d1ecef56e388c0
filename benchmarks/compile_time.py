"""Cold start: wall seconds to import, build and start the rotor, and march the first revolution
on an empty numba cache, with the numba kernels that compile longest (issue 19, goal: the first
revolution within 60 s of the start).

The measurement runs in a subprocess with a fresh XDG_CACHE_HOME in a temporary directory (two
processes compiling into one numba cache at once can break later calls; a fresh cache per
measurement is also what a fresh machine sees). A listener on numba's ``numba:compile`` event
records the wall seconds of every compile, a nested compile counted in its parent too, so the
column does not add up to the total; after each kernel, the kernels whose compile compiled it
("(python)": called from Python, or from a gufunc's build). ``--cache DIR`` reuses DIR
instead (run twice to see the warm-cache start). Print the machine load beside the figures:
the machine is shared.

Usage: python benchmarks/compile_time.py [CASE] [--top N] [--revolutions N] [--cache DIR] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "validation" / "hart2" / "bl.toml"


def _child(case: str, revolutions: int) -> dict:
    """Runs in the subprocess: the timings and the compile records of one cold start."""
    t0 = time.perf_counter()
    from numba.core import event

    records: dict[str, list] = {}
    starts: list[tuple[float, str]] = []

    def name_of(ev):
        func = getattr(ev.data["dispatcher"], "py_func", ev.data["dispatcher"])
        return f"{func.__module__}.{func.__qualname__}"

    class CompileTimer(event.Listener):
        def on_start(self, ev):
            starts.append((time.perf_counter(), name_of(ev)))

        def on_end(self, ev):
            began, name = starts.pop()
            seconds, count, parents = records.get(name, (0.0, 0, {}))
            parent = starts[-1][1] if starts else "(python)"
            parents[parent] = parents.get(parent, 0) + 1
            records[name] = [seconds + time.perf_counter() - began, count + 1, parents]

    event.register("numba:compile", CompileTimer())
    from mbrotor.io.rotor_case import load_rotor_case
    from mbrotor.rotor.builder import build_rotor

    t1 = time.perf_counter()
    loaded = load_rotor_case(case)
    rotor = build_rotor(loaded.design, loaded.flight, loaded.inflow, loaded.controls)
    plant = rotor.plant(loaded.analysis.steps_per_revolution, loaded.analysis.options)
    t2 = time.perf_counter()
    marks = [t2]
    for _ in range(revolutions):
        plant.revolution()
        marks.append(time.perf_counter())
    return {
        "imports_s": t1 - t0,
        "start_s": t2 - t1,
        "revolutions_s": [b - a for a, b in zip(marks, marks[1:], strict=False)],
        "first_revolution_at_s": marks[1] - t0 if revolutions else None,
        "compiles": records,
    }


def measure(case: Path, revolutions: int, cache: str | None) -> dict:
    """One cold start in a subprocess (fresh temporary numba cache unless ``cache`` is given)."""
    with tempfile.TemporaryDirectory(prefix="mbrotor_cold_") as fresh:
        env = dict(os.environ, XDG_CACHE_HOME=cache or fresh, PYTHONUNBUFFERED="1")
        env.pop("NUMBA_CACHE_DIR", None)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
        for key in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
            env.setdefault(key, "1")
        command = [
            sys.executable,
            __file__,
            "--child",
            str(case),
            "--revolutions",
            str(revolutions),
        ]
        start = time.perf_counter()
        proc = subprocess.run(command, capture_output=True, text=True, env=env, cwd=ROOT)
        wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"cold-start child failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    result["process_wall_s"] = wall
    result["load"] = os.getloadavg()
    return result


def report(result: dict, top: int) -> str:
    lines = [
        f"load average {result['load'][0]:.2f} {result['load'][1]:.2f} {result['load'][2]:.2f}",
        f"imports                 {result['imports_s']:7.1f} s",
        f"build + start           {result['start_s']:7.1f} s",
    ]
    for k, seconds in enumerate(result["revolutions_s"]):
        lines.append(f"revolution {k + 1:<12d} {seconds:7.1f} s")
    if result["first_revolution_at_s"] is not None:
        lines.append(f"first revolution done at {result['first_revolution_at_s']:6.1f} s")
    lines.append(f"process wall            {result['process_wall_s']:7.1f} s")
    lines.append("top compiles (wall s, count; nested compiles counted in their parents):")
    ranked = sorted(result["compiles"].items(), key=lambda kv: -kv[1][0])
    for name, (seconds, count, parents) in ranked[:top]:
        called = ", ".join(p.rsplit(".", 1)[-1] for p in sorted(parents, key=parents.get)[::-1][:3])
        lines.append(f"  {seconds:7.2f} s {count:3d}  {name}  <- {called}")
    lines.append(f"  {len(ranked)} kernels compiled")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--revolutions", type=int, default=2)
    parser.add_argument("--top", type=int, default=25)
    parser.add_argument("--cache", help="numba cache root (XDG_CACHE_HOME) to reuse")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.revolutions < 0:
        raise ValueError(f"--revolutions: expected >= 0, got {args.revolutions}")
    if args.child:
        print(json.dumps(_child(str(args.case), args.revolutions)))
        return
    result = measure(args.case.resolve(), args.revolutions, args.cache)
    print(json.dumps(result, indent=1) if args.json else report(result, args.top))


if __name__ == "__main__":
    main()

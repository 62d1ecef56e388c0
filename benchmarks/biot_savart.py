"""Speed of the Biot-Savart segment sums (wake.biot_savart) on a helical rotor wake.

1. Direct sum, segment-target interactions per second, timed alternately in one sitting
   (median of ``--repeats``): the library kernel (``induced_velocity``, method "direct") on
   numba's threads and on one thread, its float32 path, the kernel of an older revision
   (``--baseline``, read from git, compiled into the numba cache) and a plain loop (one
   thread, eq. (BS) pair by pair with branches, as a first implementation would write it).
   Accuracy: max over targets of |u - u_baseline| / |u_baseline|.
2. ``--compile``: numba compile time of wake.biot_savart on an empty cache (import and the
   first direct and tree calls, in a fresh process), this revision and the baseline.
3. Tree path (Barnes-Hut, theta, leaf size 32) against the direct path for a few wake sizes,
   the targets being the wake's own nodes (as in a free-wake step): median wall times,
   speed-up and relative RMS error.

Wake: 4 blades x 3 trailed filaments (r = 0.4, 0.7, 1.0, Gamma -0.3, -0.2, 1) over 4
contracting turns, 1 % noise, Vatistas n = 2 cores of 0.01. The machine's load average is
printed before and after (a shared machine: compare the ratios of one run). BLAS on one
thread (set before numpy).

Usage: python benchmarks/biot_savart.py [--repeats N] [--segments 8000]
       [--sizes 2000,10000,40000] [--theta 0.5] [--baseline REV] [--compile]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import importlib  # noqa: E402
import math  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from wake.biot_savart import induced_velocity, thread_count  # noqa: E402

CORE_RADIUS = 0.01
BASELINE = "d7a400c"  # the last revision with the kernel of 2.3e8 interactions/s (issue 19)
ROOT = Path(__file__).resolve().parents[1]


@njit(cache=True, error_model="numpy")
def plain_loop(targets, x1, x2, gamma, core_radius, out):
    """Eq. (BS), Vatistas n = 2 core, pair by pair on one thread, with branches: the
    reference loop."""
    for j in range(targets.shape[0]):
        px, py, pz = targets[j, 0], targets[j, 1], targets[j, 2]
        u = v = w = 0.0
        for i in range(x1.shape[0]):
            ax, ay, az = px - x1[i, 0], py - x1[i, 1], pz - x1[i, 2]
            bx, by, bz = px - x2[i, 0], py - x2[i, 1], pz - x2[i, 2]
            lx, ly, lz = x2[i, 0] - x1[i, 0], x2[i, 1] - x1[i, 1], x2[i, 2] - x1[i, 2]
            cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
            c2 = cx * cx + cy * cy + cz * cz
            n1 = math.sqrt(ax * ax + ay * ay + az * az)
            n2 = math.sqrt(bx * bx + by * by + bz * bz)
            length2 = lx * lx + ly * ly + lz * lz
            if c2 <= (1e-12 * n1 * n2) ** 2 or length2 == 0.0:
                continue  # on the line, at an end, zero length
            dot = ax * bx + ay * by + az * bz
            if dot >= 0.0:
                denom = n1 * n2 + dot
            else:
                denom = c2 / (n1 * n2 - dot)
            ratio = core_radius[i] ** 2 / (c2 / length2)  # (r_c / h)^2
            f = 1.0 / math.sqrt(1.0 + ratio * ratio)
            k = gamma[i] / (4.0 * math.pi) * (n1 + n2) * f / (n1 * n2 * denom)
            u, v, w = u + k * cx, v + k * cy, w + k * cz
        out[j, 0], out[j, 1], out[j, 2] = u, v, w


def helical_wake(n_segments: int, seed: int = 0):
    """Segments (x1, x2, gamma) of the benchmark wake, about n_segments of them."""
    rng = np.random.default_rng(seed)
    per_filament = max(2, n_segments // 12)
    zeta = np.linspace(0.0, 8.0 * math.pi, per_filament + 1)
    x1, x2, gamma = [], [], []
    for blade in range(4):
        for r, g in ((0.4, -0.3), (0.7, -0.2), (1.0, 1.0)):
            psi = 0.5 * math.pi * blade - zeta
            rr = r * (0.78 + 0.22 * np.exp(-zeta / 2.0))
            pts = np.column_stack([rr * np.cos(psi), rr * np.sin(psi), -0.05 * zeta])
            pts += 0.01 * rng.normal(size=pts.shape)
            x1.append(pts[:-1])
            x2.append(pts[1:])
            gamma.append(np.full(per_filament, g))
    return np.concatenate(x1), np.concatenate(x2), np.concatenate(gamma)


def baseline_source(rev: str) -> Path | None:
    """wake/biot_savart.py of revision rev, written once under the cache folder (a stable path
    and mtime, so numba's cache serves it from the second run on); None without git."""
    folder = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "mbrotor" / "bench"
    path = folder / f"biot_savart_{rev}.py"
    if not path.exists():
        show = ["git", "-C", str(ROOT), "show", f"{rev}:wake/biot_savart.py"]
        try:
            source = subprocess.run(show, check=True, capture_output=True, text=True).stdout
        except (OSError, subprocess.CalledProcessError) as error:
            print(f"  (no baseline: git show {rev} failed: {error})")
            return None
        folder.mkdir(parents=True, exist_ok=True)
        path.write_text(source)
    return path


def load_module(path: Path):
    """Import path as a top-level module (numba's cache re-imports it by name)."""
    sys.path.insert(0, str(path.parent))
    return importlib.import_module(path.stem)


def alternate(funcs: dict, repeats: int) -> dict:
    """Median wall time of each function, the functions called in turn repeats times (after
    one warm-up round: lazy compilation, thread pool start)."""
    for func in funcs.values():
        func()
    times = {name: [] for name in funcs}
    for _ in range(repeats):
        for name, func in funcs.items():
            start = time.perf_counter()
            func()
            times[name].append(time.perf_counter() - start)
    return {name: float(np.median(t)) for name, t in times.items()}


def max_relative_error(u, reference) -> float:
    return float(np.max(np.linalg.norm(u - reference, axis=1) / np.linalg.norm(reference, axis=1)))


def direct_sum(repeats: int, n_segments: int, baseline: str) -> None:
    x1, x2, gamma = helical_wake(n_segments)
    targets = np.ascontiguousarray(np.concatenate([x1, x2[-1:]]))
    rc = np.full(x1.shape[0], CORE_RADIUS)
    pairs = targets.shape[0] * x1.shape[0]
    threads = thread_count()
    results = {}

    def library(name, func, precision="float64", use=threads):
        def run():
            numba.set_num_threads(use)
            try:
                results[name] = func(targets, x1, x2, gamma, rc, precision=precision)
            finally:
                numba.set_num_threads(threads)

        return run

    funcs = {
        f"new, {threads} threads": library("new", induced_velocity),
        "new, 1 thread": library("new1", induced_velocity, use=1),
        f"new float32, {threads} threads": library("float32", induced_velocity, "float32"),
    }
    path = baseline_source(baseline)
    if path is not None:
        old = load_module(path).induced_velocity
        funcs[f"old ({baseline}), {threads} threads"] = lambda: results.update(
            old=old(targets, x1, x2, gamma, rc)
        )
    out = np.zeros((targets.shape[0], 3))
    funcs["plain loop, 1 thread"] = lambda: plain_loop(targets, x1, x2, gamma, rc, out)
    times = alternate(funcs, repeats)
    plain = times["plain loop, 1 thread"]
    print(f"direct sum, {x1.shape[0]} segments x {targets.shape[0]} targets, median of {repeats}")
    print(f"  {'kernel':<28} {'interactions/s':>14} {'s':>7} {'/ plain':>8} {'/ old':>7}")
    old_time = next((t for name, t in times.items() if name.startswith("old")), math.nan)
    for name, t in times.items():
        print(f"  {name:<28} {pairs / t:14.3e} {t:7.3f} {plain / t:8.2f} {old_time / t:7.2f}")
    reference = results.get("old", out)
    label = f"old ({baseline})" if "old" in results else "plain loop"
    print(f"  max relative error against {label}:")
    for name in ("new", "new1", "float32"):
        print(f"    {name:<8} {max_relative_error(results[name], reference):.2e}")
    if "old" in results:
        print(f"    {'plain':<8} {max_relative_error(out, reference):.2e}")


def compile_seconds(module: Path | None) -> tuple[float, float]:
    """(wall, CPU) seconds of import + first direct and tree calls in a fresh process with an
    empty numba cache."""
    name = "wake.biot_savart" if module is None else module.stem
    setup = "" if module is None else f"import sys; sys.path.insert(0, {str(module.parent)!r}); "
    code = (
        f"{setup}import time; t, c = time.perf_counter(), time.process_time(); "
        f"import numpy as np; import {name} as b; "
        "x = np.random.default_rng(0).random((64, 3)); "
        "b.induced_velocity(x, x[:32], x[32:], 1.0, 0.01); "
        "b.induced_velocity(x, x[:32], x[32:], 1.0, 0.01, method='tree'); "
        "print(time.perf_counter() - t, time.process_time() - c)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(ROOT)}
        run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(run.stderr)
    wall, cpu = run.stdout.split()[-2:]
    return float(wall), float(cpu)


def compile_time(baseline: str, repeats: int) -> None:
    path = baseline_source(baseline)
    print("compile on an empty numba cache (import + first direct and tree calls, fresh process,")
    print(f"alternately, median of {repeats}): wall s, CPU s")
    runs = {"this revision": None} | ({f"baseline {baseline}": path} if path else {})
    seconds = {name: [] for name in runs}
    for _ in range(repeats):
        for name, module in runs.items():
            seconds[name].append(compile_seconds(module))
    for name, values in seconds.items():
        wall, cpu = np.median(np.array(values), axis=0)
        print(f"  {name:<24} {wall:6.1f} {cpu:6.1f}")


def tree_against_direct(sizes, theta: float, repeats: int) -> None:
    print(f"tree (theta {theta}, leaf 32) vs direct, targets = wake nodes, median of {repeats}")
    print(f"  {'segments':>8}  {'direct s':>9}  {'tree s':>8}  {'speed-up':>8}  {'rms error':>9}")
    for size in sizes:
        x1, x2, gamma = helical_wake(size)
        targets = np.concatenate([x1, x2[-1:]])
        results = {}

        def run(method, results=results, targets=targets, x1=x1, x2=x2, gamma=gamma):
            results[method] = induced_velocity(
                targets, x1, x2, gamma, CORE_RADIUS, method=method, theta=theta
            )

        times = alternate({m: lambda m=m: run(m) for m in ("direct", "tree")}, repeats)
        diff = results["tree"] - results["direct"]
        rms = math.sqrt(np.mean(np.sum(diff**2, 1)) / np.mean(np.sum(results["direct"] ** 2, 1)))
        direct, tree = times["direct"], times["tree"]
        print(f"  {x1.shape[0]:8d}  {direct:9.3f}  {tree:8.3f}  {direct / tree:8.2f}  {rms:9.2e}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--segments", type=int, default=8000)
    parser.add_argument("--sizes", default="2000,10000,40000")
    parser.add_argument("--theta", type=float, default=0.5)
    parser.add_argument("--baseline", default=BASELINE, help="git revision of the old kernel")
    parser.add_argument("--compile", action="store_true", help="also time compilation")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")
    direct_sum(args.repeats, args.segments, args.baseline)
    if args.compile:
        compile_time(args.baseline, args.repeats)
    if args.sizes:
        tree_against_direct([int(s) for s in args.sizes.split(",")], args.theta, args.repeats)
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()

"""Wall time of whole trims as a user runs them, and of the first run on an empty numba cache.

Runs ``mbrotor trim CASE --no-figures`` in a subprocess and reads its progress lines as they
arrive: the seconds from the start of the process to the first progress line (imports and the
kernels compiled at import), to the end of the first revolution (every kernel of a march
compiled or loaded) and to the end; the revolutions marched, the trimmed controls and the
wall time per revolution after the first.

1. ``--cold``: with an empty numba cache (a fresh XDG_CACHE_HOME), as on a fresh machine
   (issue 19's goal: the first revolution within 60 s of the start).
2. By default: the warm cache of this process's XDG_CACHE_HOME (the trim's own wall time;
   goal 30 s for validation/hart2/bl.toml).

Extra ``mbrotor trim`` arguments after ``--``. Print the machine load (uptime) beside the
figures: the machine is shared.

Usage: python benchmarks/trim_wall.py [CASE] [--cold] [--repeats N] [-- ARGS]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT = Path(__file__).resolve().parents[1] / "validation" / "hart2" / "bl.toml"
REVOLUTION = re.compile(r"^rev (\d+)/")


def one_trim(case: Path, cache: str, extra: list[str]) -> dict:
    """Timings of one ``mbrotor trim`` subprocess with numba's cache under ``cache``."""
    env = dict(os.environ, XDG_CACHE_HOME=cache, PYTHONUNBUFFERED="1", OPENBLAS_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as out:
        command = [sys.executable, "-m", "mbrotor", "trim", str(case), "-o", f"{out}/trim.h5"]
        command += ["--no-figures", "--force", *extra]
        start = time.perf_counter()
        first_line = first_revolution = None
        revolutions, lines = 0, []
        with subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
        ) as proc:
            for line in proc.stdout:
                now = time.perf_counter() - start
                lines.append(line.rstrip())
                first_line = now if first_line is None else first_line
                match = REVOLUTION.match(line.strip())
                if match:
                    revolutions = int(match.group(1))
                    if first_revolution is None:
                        first_revolution = now
        total = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"mbrotor trim failed ({proc.returncode}):\n" + "\n".join(lines[-20:]))
    controls = [ln.split()[1] for ln in lines if re.match(r"^\s*theta(0|1c|1s)\s", ln)]
    after_first = (total - first_revolution) / max(revolutions - 1, 1)
    return dict(
        first_line=first_line,
        first_revolution=first_revolution,
        total=total,
        revolutions=revolutions,
        per_revolution=after_first,
        controls=controls,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--cold", action="store_true", help="an empty numba cache")
    parser.add_argument("--repeats", type=int, default=1)
    args, extra = parser.parse_known_args()
    extra = [a for a in extra if a != "--"]
    print(f"load: {os.getloadavg()[0]:.2f} (1 min)")
    for k in range(args.repeats):
        if args.cold:
            with tempfile.TemporaryDirectory() as cache:
                r = one_trim(args.case, cache, extra)
        else:
            cache = os.environ.get("XDG_CACHE_HOME", str(Path.home() / ".cache"))
            r = one_trim(args.case, cache, extra)
        print(
            f"run {k + 1}: first line {r['first_line']:.1f} s, first revolution "
            f"{r['first_revolution']:.1f} s, total {r['total']:.1f} s, {r['revolutions']} "
            f"revolutions, {r['per_revolution']:.2f} s per revolution after the first; "
            f"controls (deg) {', '.join(r['controls'])}"
        )
    print(f"load: {os.getloadavg()[0]:.2f} (1 min)")


if __name__ == "__main__":
    main()

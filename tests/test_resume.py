"""Checkpoint and restart (mbrotor.io.checkpoint; docs/commands.md "Resume"): a run or trim
taken on from the file a kill left gives results BIT-IDENTICAL to an uninterrupted run's,
every dataset and the content digest.

A kill is simulated in-process, which is exact and fast: the file on disk is copied at a
random moment of the uninterrupted run (after a flush of `mbrotor run`, which may be rows
past the last checkpoint; after a revolution's checkpoint of `mbrotor trim`), and the copy is
what a `kill -9` at that moment leaves (tests/test_chaos.py kills real processes). The resume
must then refuse a case file whose text changed, and sweeps take a case on from its leftover
`.partial` file.
"""

from __future__ import annotations

import random
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from test_run import rotor_case
from test_trim_end_to_end import write_case

from mbrotor.commands.run import run_case, run_file
from mbrotor.commands.trim import trim_case, trim_file
from mbrotor.io.case import load_case
from mbrotor.io.case_build import build
from mbrotor.io.digest import VOLATILE_ATTRIBUTES, content_digest
from mbrotor.io.hdf5_files import partial_path
from mbrotor.io.results import ResultsWriter
from mbrotor.io.rotor_case import load_rotor_case

#: root attributes of a trim file that are wall-clock timings, not results
TIMINGS = frozenset({"wall_s", "real_time_ratio", "real_time_ratio_median"})
SEED = 21  # the random kill points; any seed must pass


def datasets(path) -> dict:
    """Every dataset of a file, by name."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(
            lambda name, obj: (
                out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None
            )
        )
    return out


def assert_identical(a, b, ignore=frozenset()) -> None:
    """Same datasets, bit for bit, and the same content digest (``ignore``: attributes)."""
    da, db = datasets(a), datasets(b)
    assert sorted(da) == sorted(db)
    for name in da:
        x, y = np.asarray(da[name]), np.asarray(db[name])
        assert x.dtype == y.dtype and x.shape == y.shape, name
        if x.dtype == object:  # strings
            assert x.tolist() == y.tolist(), f"{name} differs"
        else:
            assert x.tobytes() == y.tobytes(), f"{name} differs"
    skip = VOLATILE_ATTRIBUTES | ignore
    assert content_digest(a, skip) == content_digest(b, skip)


# -- mbrotor run ---------------------------------------------------------------------------


def run_with_copies(case: Path, out: Path, folder: Path, flushes: set[int]) -> dict[int, Path]:
    """Run ``case`` to ``out`` uninterrupted, copying its ``.partial`` after the flushes
    numbered in ``flushes`` (what a kill right then leaves)."""
    copies, count = {}, [0]
    flush = ResultsWriter.flush

    def copying(self):
        flush(self)
        count[0] += 1
        if count[0] in flushes and self._file is not None:
            copies[count[0]] = shutil.copy(self.partial_path, folder / f"kill{count[0]}.partial")

    ResultsWriter.flush = copying
    try:
        outcome = run_case(build(load_case(case)), out, progress=None, handle_sigint=False)
    finally:
        ResultsWriter.flush = flush
    assert outcome.status == "complete"
    return {k: Path(v) for k, v in copies.items()}


def test_a_run_resumed_from_a_kill_at_random_flushes_is_bit_identical(tmp_path):
    case = rotor_case(tmp_path, t_end=0.8)  # 160 steps of 5 ms, 2.5 revolutions at 20 rad/s
    reference = tmp_path / "reference.h5"
    picks = set(random.Random(SEED).sample(range(2, 50), 3)) | {30}  # flush_every = 3 steps
    copies = run_with_copies(case, reference, tmp_path, picks)
    assert sorted(copies) == sorted(picks)
    with h5py.File(reference, "r") as f:
        assert "checkpoint" not in f  # a complete file drops it
        stamped = f.attrs["content_digest"]
    resumed_rows = []
    for k, copy in copies.items():
        out = tmp_path / f"resumed{k}.h5"
        shutil.copy(copy, partial_path(out))
        with h5py.File(copy, "r") as f:
            slot = int(f["checkpoint"].attrs["current"]) if "checkpoint" in f else -1
            if slot >= 0:
                resumed_rows.append(int(f[f"checkpoint/{slot}/counters"][0]))
        assert run_file(case, out, resume=True, progress=None) == 0
        assert_identical(reference, out)
        with h5py.File(out, "r") as f:
            assert f.attrs["content_digest"] == stamped  # the stamp compares the files
    assert resumed_rows and max(resumed_rows) > 1  # some resumed from a checkpoint


def test_run_resume_refuses_a_changed_case_text(tmp_path, capsys):
    case = rotor_case(tmp_path, t_end=0.8)
    copies = run_with_copies(case, tmp_path / "reference.h5", tmp_path, {40})
    out = tmp_path / "resumed.h5"
    shutil.copy(copies[40], partial_path(out))
    case.write_text(case.read_text() + "# one comment more\n")
    assert run_file(case, out, resume=True, progress=None) == 2
    said = capsys.readouterr().err
    assert "another case text" in said and "resumed.h5.partial" in said
    assert partial_path(out).is_file() and not out.exists()  # left as it was
    assert run_file(case, out, resume=True, force=True, progress=None) == 2  # one or the other


# -- mbrotor trim --------------------------------------------------------------------------


def trim_copying_partials(case_path: Path, out: Path):
    """Trim ``case_path`` uninterrupted into ``out``, copying the ``.partial`` file beside it
    after every revolution's checkpoint: the outcome and the copies by revolution."""
    import mbrotor.commands.trim as command

    folder = out.parent
    copies, write = {}, command.write_trim

    def copying(path, case, outcome, rotor, comparisons=()):
        written = write(path, case, outcome, rotor, comparisons)
        if outcome.status == "running":
            copies[outcome.revolutions] = shutil.copy(written, folder / f"rev{outcome.revolutions}")
        return written

    command.write_trim = copying
    try:
        outcome, _, _, _ = trim_case(load_rotor_case(case_path), out)
    finally:
        command.write_trim = write
    return outcome, {k: Path(v) for k, v in copies.items()}


@pytest.fixture(scope="module")
def trimmed(tmp_path_factory):
    """An uninterrupted trim of the stiff rotor of tests/test_trim_end_to_end.py, with the
    ``.partial`` file copied after every revolution's checkpoint, and the phase it was in."""
    folder = tmp_path_factory.mktemp("trim")
    case_path = write_case(folder, settle=2)
    out = folder / "reference.h5"
    outcome, copies = trim_copying_partials(case_path, out)
    assert outcome.status == "complete"
    return folder, case_path, out, copies


def _stage(copy: Path) -> str:
    from mbrotor.rotor.trim_run import decode_checkpoint

    with h5py.File(copy, "r") as f:
        run = decode_checkpoint(f["checkpoint/state"][()].tobytes()).run
    return run.stage if run.trim is None else f"{run.stage}:{run.trim.phase}"


def test_a_trim_resumed_from_a_kill_in_each_phase_is_bit_identical(trimmed):
    folder, case, reference, copies = trimmed
    by_stage: dict[str, list[int]] = {}
    for revolution, copy in sorted(copies.items()):
        by_stage.setdefault(_stage(copy), []).append(revolution)
    assert {"settle", "trim:perturb", "trim:update"} <= set(by_stage), by_stage
    pick = random.Random(SEED)
    for stage, revolutions in sorted(by_stage.items()):
        revolution = pick.choice(revolutions)
        out = folder / f"resumed{revolution}.h5"
        shutil.copy(copies[revolution], partial_path(out))
        code = trim_file(case, out, resume=True, figures=False, progress=None)
        assert code == 0, stage
        assert_identical(reference, out, ignore=TIMINGS)
        with h5py.File(out, "r") as f:
            assert f.attrs["status"] == "complete" and "checkpoint" not in f


def test_a_trim_stopped_on_request_resumes_from_its_final_file(trimmed, tmp_path):
    folder, case, reference, copies = trimmed
    from mbrotor.io.rotor_case import load_rotor_case as load

    out = tmp_path / "stopped.h5"
    outcome, _, written, _ = trim_case(load(case), out, stop_requested=lambda: True)
    assert outcome.status == "interrupted" and written == out  # the first Ctrl-C's file
    with h5py.File(out, "r") as f:
        assert "checkpoint/state" in f and int(f["checkpoint"].attrs["revolutions"]) == 1
    assert trim_file(case, out, resume=True, figures=False, progress=None) == 0
    assert_identical(reference, out, ignore=TIMINGS)


def test_trim_resume_refuses_a_changed_case_text_and_a_complete_file(trimmed, tmp_path, capsys):
    folder, case, reference, copies = trimmed
    changed = tmp_path / "changed.toml"
    changed.write_text(case.read_text().replace("[rotor]", "# edited\n[rotor]", 1))
    shutil.copy(case.parent / "stiff.csv", tmp_path / "stiff.csv")
    out = tmp_path / "out.h5"
    shutil.copy(copies[3], partial_path(out))
    assert trim_file(changed, out, resume=True, figures=False, progress=None) == 2
    assert "another case text" in capsys.readouterr().err
    assert trim_file(case, reference, resume=True, figures=False, progress=None) == 2
    assert "nothing to resume" in capsys.readouterr().err


# -- sweeps --------------------------------------------------------------------------------


def test_a_sweep_case_goes_on_from_the_partial_file_a_lost_attempt_left(tmp_path):
    from mbrotor.commands.sweep import CaseTask, run_case_task

    case = rotor_case(tmp_path, t_end=0.8)
    copies = run_with_copies(case, tmp_path / "reference.h5", tmp_path, {35})
    out_dir = tmp_path / "sweep"
    out_dir.mkdir()
    shutil.copy(copies[35], out_dir / "case_0000.attempt-0123456789ab.h5.partial")
    task = CaseTask("case_0000", case.read_text(), "h", str(case), str(out_dir), "run", {})
    record = run_case_task(task)
    assert record["status"] == "complete" and record["resumed"] is True, record
    assert_identical(tmp_path / "reference.h5", out_dir / "case_0000.h5")
    assert not list(out_dir.glob("*.partial"))


def test_a_partial_file_killed_while_it_was_created_starts_afresh(tmp_path):
    """A `.partial` whose HDF5 header never reached the disk holds no checkpoint: --resume
    starts the run afresh (and gives the uninterrupted file) instead of failing."""
    case = rotor_case(tmp_path, t_end=0.1)
    reference, out = tmp_path / "reference.h5", tmp_path / "out.h5"
    assert run_file(case, reference, progress=None) == 0
    partial_path(out).write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(200))  # a signature, no header
    assert run_file(case, out, resume=True, progress=None) == 0
    assert_identical(reference, out)

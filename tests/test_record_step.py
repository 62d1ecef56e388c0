"""The recorded revolution at a step of its own (`[analysis] record_azimuth_step_deg`,
mbrotor/rotor/trim_run.py): the rotor marches at its step, then the plant switches to the
record step, marches one transition revolution and records at it; a run killed after the
switch resumes bit for bit (the step is not in the plant's checkpoint: the run's state says
it). The rotor of tests/test_trim_end_to_end.py at fixed controls (no [trim]: the path to the
recorded revolution is the trim's, without its cost)."""

from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest
from test_resume import TIMINGS, assert_identical, trim_copying_partials
from test_trim_end_to_end import STEP_DEG, write_case

from mbrotor.commands.trim import trim_case, trim_file
from mbrotor.io.case_keys import CaseError
from mbrotor.io.hdf5_files import partial_path
from mbrotor.io.rotor_case import load_rotor_case

RECORD_DEG = STEP_DEG / 3.0


def _case(folder, record_deg=None):
    path = write_case(folder, trim=False, settle=1)
    if record_deg is not None:
        text = path.read_text().replace(
            "settle_revolutions = 1",
            f"settle_revolutions = 1\nrecord_azimuth_step_deg = {record_deg}",
        )
        path.write_text(text)
    return path


@pytest.fixture(scope="module")
def refined(tmp_path_factory):
    """A run recorded at a third of its step, the ``.partial`` copied after each revolution."""
    folder = tmp_path_factory.mktemp("record_step")
    path = _case(folder, RECORD_DEG)
    out = folder / "refined.h5"
    outcome, copies = trim_copying_partials(path, out)
    assert outcome.status == "complete", outcome.message
    return path, out, outcome, copies


def test_the_recorded_revolution_marches_at_the_record_step(refined, tmp_path):
    _, _, outcome, _ = refined
    time = np.asarray(outcome.record.time)
    period = time[-1] - time[0] + (time[1] - time[0])
    assert time.size == round(360.0 / RECORD_DEG)
    np.testing.assert_allclose(np.diff(time), period / time.size, rtol=1e-9)
    # the same rotor recorded at its own step: the mean thrusts differ by the coarse step's
    # integration error ((Omega dt)^2/12 on the dynamic pressure: +1.4 % at 15 deg against
    # 0.15 % at 5 deg, docs/case-format.md [analysis]) and the start transient, not more
    coarse, _, _, _ = trim_case(load_rotor_case(_case(tmp_path)), tmp_path / "coarse.h5")
    fine, ref = outcome.record.mean_loads(), coarse.record.mean_loads()
    assert abs(ref[0] - fine[0]) < 0.02 * ref[0]
    assert coarse.revolutions == outcome.revolutions - 1  # the transition revolution


def test_a_run_killed_after_the_switch_resumes_bit_for_bit(refined, tmp_path):
    from mbrotor.rotor.trim_run import decode_checkpoint

    path, reference, _, copies = refined
    after = []
    for revolution, copy in sorted(copies.items()):
        with h5py.File(copy, "r") as f:
            run = decode_checkpoint(f["checkpoint/state"][()].tobytes()).run
        if run.refined:
            after.append(revolution)
    assert after, "no checkpoint was taken after the switch to the record step"
    out = tmp_path / "resumed.h5"
    shutil.copy(copies[after[0]], partial_path(out))
    assert trim_file(path, out, resume=True, figures=False, progress=None) == 0
    assert_identical(reference, out, ignore=TIMINGS)


def test_a_record_step_that_does_not_divide_the_revolution_is_refused(tmp_path):
    path = _case(tmp_path, 7.0)
    with pytest.raises(CaseError, match="record_azimuth_step_deg"):
        load_rotor_case(path)

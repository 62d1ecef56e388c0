"""Articulated rotors and rigid blades in rotor case files (docs/case-format.md, "[hub]")."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from mbrotor.io.case_keys import CaseError
from mbrotor.io.rotor_case import parse_rotor_case
from mbrotor.rotor.description import RigidBlade
from mbrotor.rotor.hubs import ArticulatedHub

HOVER = Path(__file__).resolve().parents[1] / "validation" / "uh60" / "hover.toml"


def text(**replace) -> str:
    out = HOVER.read_text()
    for old, new in replace.items():
        assert old in out, old
        out = out.replace(old, new)
    return out


def test_the_uh60_case_reads_as_documented():
    case = parse_rotor_case(text(), HOVER)
    hub, blade = case.design.hub, case.design.blade
    assert isinstance(hub, ArticulatedHub) and isinstance(blade, RigidBlade)
    assert (hub.flap_hinge, hub.lag_hinge, hub.order) == (0.37, 0.37, "flap-lag")
    assert hub.lag_damper == 27116.0 and hub.pitch_stiffness is None
    assert blade.sections.values["m"][0] * (8.2 - 0.37) == pytest.approx(128.0)
    assert case.design.speed * 60.0 / (2.0 * math.pi) == pytest.approx(258.0, rel=1e-5)
    assert case.targets.thrust == 60710.0
    assert blade.formulation == "hinge-coordinates"


MISTAKES = [
    ({"flap_hinge = 0.37": "flap_hinge = 9.0"}, "hub.flap_hinge", "inside the radius"),
    ({"lag_damper = 27116.0": "lag_damper = -1.0"}, "hub.lag_damper", ">= 0"),
    ({"lag_hinge = 0.37": "lag_hinge = 0.2"}, "hub.flap_hinge", "inboard"),
    ({'order = "flap-lag"': 'order = "pitch-flap"'}, "hub.order", "flap-lag"),
    (
        {'hub = "articulated"': 'hub = "articulated"\npitch_bearing = 0.5'},
        "rotor.pitch_bearing",
        "in [hub]",
    ),
    ({'hub = "articulated"': 'hub = "teetering"'}, "rotor.hub", "hingeless"),
    (
        {"mass = 128.0": "mass = 128.0\nstructural_damping = 0.001"},
        "blade.structural_damping",
        "rigid",
    ),
    ({"mass = 128.0": ""}, "blade", "mass"),
    ({'model = "rigid"': 'model = "elastic"'}, "blade.mass", "rigid"),
    (
        {'model = "rigid"': 'model = "elastic"', "mass = 128.0": 'sections = "x.csv"'},
        "blade.formulation",
        "rigid",
    ),
    (
        {'formulation = "hinge-coordinates"': 'formulation = "lumped"'},
        "blade.formulation",
        "hinge-coordinates",
    ),
    (
        {"lag_damper = 27116.0": "lag_damper = 27116.0\npitch_stiffness = 1e5"},
        "hub.pitch_stiffness",
        "hinge coordinates",
    ),
    (
        {"stations = 20": 'stations = 20\nunsteady = "leishman-beddoes"'},
        "aero.unsteady",
        "quasi-steady",
    ),
    (
        {'hub = "articulated"': 'hub = "articulated"\nshaft = "free"\ndrive_inertia = 2000.0'},
        "rotor.shaft",
        "prescribed rotor speed",
    ),
]


@pytest.mark.parametrize(("edits", "key", "message"), MISTAKES)
def test_mistakes_name_the_key(edits, key, message):
    with pytest.raises(CaseError) as info:
        parse_rotor_case(text(**edits), HOVER)
    assert info.value.key == key and message in str(info.value)


def test_a_hingeless_rotor_refuses_a_hub_table():
    bl = (HOVER.parents[1] / "hart2" / "bl.toml").read_text() + "\n[hub]\nflap_hinge = 0.1\n"
    with pytest.raises(CaseError, match="articulated"):
        parse_rotor_case(bl, HOVER.parents[1] / "hart2" / "bl.toml")


@pytest.mark.parametrize(
    ("model", "kind"),
    [("glauert", "Glauert"), ("peters-haquang", "PetersHaQuang"), ("chen", "Chen")],
)
def test_every_inflow_model_is_selectable(model, kind):
    case = parse_rotor_case(text(**{'model = "pitt-peters"': f'model = "{model}"'}), HOVER)
    assert type(case.inflow).__name__ == kind and case.inflow_name == model


def test_the_state_space_wake_reads_its_keys():
    edit = (
        'model = "state-space-wake"\nwake_age = 0.4\nmarker_spacing_deg = 10.0\ncore_radius = 0.41'
    )
    case = parse_rotor_case(text(**{'model = "pitt-peters"': edit}), HOVER)
    w = case.inflow
    assert (w.n_blades, w.dzeta, w.core_radius) == (4, pytest.approx(math.radians(10.0)), 0.41)
    assert w.wake_age == pytest.approx(0.4, abs=math.radians(10.0) / case.design.speed)


@pytest.mark.parametrize(
    ("edit", "key", "message"),
    [
        ('model = "state-space-wake"\nwake_age = 0.001', "inflow.wake_age", "fewer than 3 markers"),
        ('model = "pitt-peters"\nwake_age = 0.4', "inflow.wake_age", "state-space-wake"),
        ('model = "chen"\nstates = 4', "inflow.states", "3 or 5"),
        ('model = "glauert"\nmax_harmonic = 2', "inflow.max_harmonic", "peters-he"),
    ],
)
def test_inflow_mistakes_name_the_key(edit, key, message):
    with pytest.raises(CaseError) as info:
        parse_rotor_case(text(**{'model = "pitt-peters"': edit}), HOVER)
    assert info.value.key == key and message in str(info.value)


def test_a_nonlinear_lag_damper_from_a_table(tmp_path):
    table = tmp_path / "damper.csv"
    table.write_text(
        "# blow-off lag damper\nrate_rad_s, torque_Nm\n"
        "-1.0, -9000\n0.0, 0.0\n0.2, 6000\n1.0, 9000\n"
    )
    case_file = tmp_path / "uh60.toml"
    case_file.write_text(
        text(**{"lag_damper = 27116.0": f'lag_damper = 0.0\nlag_damper_table = "{table}"'})
    )
    from mbrotor.io.rotor_case import load_rotor_case

    damper = load_rotor_case(case_file).design.hub.lag_damper_table
    assert damper(0.1) == pytest.approx(3000.0) and damper(-0.5) == pytest.approx(-4500.0)


@pytest.mark.parametrize(
    ("rows", "line", "words"),
    [
        ("rate_rad_s, torque_Nm\n0.0, 0\n0.0, 1\n", 3, "rise"),
        ("rate_rad_s, torque_Nm\n-1.0, 5\n1.0, 5\n", 2, "dissipates"),
        ("rate, torque\n0, 0\n1, 1\n", 1, "columns"),
        ("rate_rad_s, torque_Nm\n0, 0\n1, x\n", 3, "numbers"),
    ],
)
def test_a_bad_damper_table_names_its_line(tmp_path, rows, line, words):
    table = tmp_path / "damper.csv"
    table.write_text(rows)
    case_file = tmp_path / "uh60.toml"
    case_file.write_text(text(**{"lag_damper = 27116.0": f'lag_damper_table = "{table}"'}))
    from mbrotor.io.rotor_case import load_rotor_case

    with pytest.raises(CaseError) as info:
        load_rotor_case(case_file)
    assert info.value.line == line and words in str(info.value) and "damper.csv" in str(info.value)


BEAM = {'formulation = "hinge-coordinates"': 'formulation = "stiff-beam"'}


def test_unsteady_sections_are_selectable_and_exclusive():
    case = parse_rotor_case(
        text(**{"stations = 20": 'stations = 20\nunsteady = "leishman-beddoes"'} | BEAM), HOVER
    )
    assert case.design.aero.unsteady is not None
    both = 'stations = 20\nunsteady = "leishman-beddoes"\nnoncirculatory_pitch_rate = true'
    with pytest.raises(CaseError, match="use one"):
        parse_rotor_case(text(**{"stations = 20": both} | BEAM), HOVER)


def test_a_free_shaft_from_the_case_file():
    edit = 'hub = "articulated"\nshaft = "free"\ndrive_inertia = 2000.0\nshaft_torque = 0.0'
    edit += "\ngovernor_kp = 5e4"
    shaft = parse_rotor_case(text(**{'hub = "articulated"': edit} | BEAM), HOVER).design.shaft
    assert (shaft.inertia, shaft.torque, shaft.governor.proportional) == (2000.0, 0.0, 5e4)


@pytest.mark.parametrize(
    ("edit", "key", "words"),
    [
        ('shaft = "free"', "rotor.drive_inertia", "drive_inertia"),
        ('shaft = "free"\ndrive_inertia = 0.0', "rotor.drive_inertia", "positive"),
        ("drive_inertia = 10.0", "rotor.drive_inertia", "shaft = 'free'"),
        ('shaft = "free"\ndrive_inertia = 1.0\ngovernor_ki = 3.0', "rotor.governor_kp", "governor"),
    ],
)
def test_free_shaft_mistakes_name_the_key(edit, key, words):
    with pytest.raises(CaseError) as info:
        parse_rotor_case(text(**{'hub = "articulated"': 'hub = "articulated"\n' + edit}), HOVER)
    assert info.value.key == key and words in str(info.value)


def test_gusts_from_parameters_and_from_a_table(tmp_path):
    table = tmp_path / "gust.csv"
    table.write_text("t, u, v, w\n0.0, 0, 0, 0\n0.5, 1.0, 0, 2.0\n1.0, 0, 0, 0\n")
    gusts = (
        '[[flight.gusts]]\nshape = "sine"\nstart = 0.5\nduration = 1.0\n'
        "u = -2.0\nv = -2.0\nw = 1.5\n"
        f'[[flight.gusts]]\nshape = "table"\nfile = "{table}"\n'
    )
    body = text().replace("[inflow]", gusts + "\n[inflow]")
    case_file = tmp_path / "gusty.toml"
    case_file.write_text(body)
    from mbrotor.io.rotor_case import load_rotor_case

    sine, tabulated = load_rotor_case(case_file).flight.gusts
    assert sine.velocity(0.75) == pytest.approx([-2.0, -2.0, 1.5])
    assert tabulated.velocity(0.25) == pytest.approx([0.5, 0.0, 1.0])


@pytest.mark.parametrize(
    ("entry", "rows", "key", "line", "words"),
    [
        ('shape = "table"\nfile = "G"', "t, u, v, w\n0, 0, 0, 0\n0, 1, 0, 0\n", None, 3, "rise"),
        ('shape = "sine"\nstart = 0.0', "", "flight.gusts[0]", None, "duration"),
        ('shape = "gale"', "", "flight.gusts[0].shape", None, "step"),
        (
            'shape = "step"\nfile = "G"',
            "t, u, v, w\n0, 0, 0, 0\n1, 1, 0, 0\n",
            "flight.gusts[0].file",
            None,
            "table",
        ),
    ],
)
def test_gust_mistakes_name_the_key_or_line(tmp_path, entry, rows, key, line, words):
    table = tmp_path / "gust.csv"
    table.write_text(rows)
    entry = entry.replace('"G"', f'"{table}"')
    case_file = tmp_path / "gusty.toml"
    case_file.write_text(text().replace("[inflow]", f"[[flight.gusts]]\n{entry}\n\n[inflow]"))
    from mbrotor.io.rotor_case import load_rotor_case

    with pytest.raises(CaseError) as info:
        load_rotor_case(case_file)
    assert words in str(info.value)
    if key is not None:
        assert info.value.key == key
    if line is not None:
        assert info.value.line == line and "gust.csv" in str(info.value)

"""Rotor case files: a rotor from a few parameters, its flight condition, inflow, controls
and trim targets (docs/case-format.md, "Rotor cases").

A TOML file whose top level holds ``[rotor]`` is a rotor case. Tables: ``[case]``,
``[rotor]``, ``[blade]``, ``[aero]`` (with ``[[aero.airfoils]]``), ``[flight]``,
``[inflow]``, ``[controls]`` (with ``[[controls.hhc]]``), ``[trim]``, ``[aircraft]``,
``[autorotation]``, ``[analysis]`` and ``[output]``. Every value is checked by
:class:`mbrotor.io.case_keys.Table`: unknown keys, wrong types, missing files and
unphysical values are :class:`CaseError` naming the file and the key.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from aero.airfoil import Airfoil, LinearAirfoil
from aero.airfoil_model import SECTIONS as SHIPPED_AIRFOILS
from aero.airfoil_model import shipped_table_path
from aero.c81 import C81FormatError, read_c81
from aero.inflow import InflowModel
from aero.sections import AirData
from aero.unsteady import LeishmanBeddoes
from elements.joints import DamperTable
from mbrotor.aeroelastic.controls import Controls
from mbrotor.io.analysis_case import check_linear_map, rotor_analysis
from mbrotor.io.autorotation_case import autorotation_request
from mbrotor.io.case import read_case_text
from mbrotor.io.case_keys import CaseError, Table
from mbrotor.io.curve_file import read_curve
from mbrotor.io.gust_case import gusts
from mbrotor.io.hdf5_files import PARTIAL_SUFFIX
from mbrotor.io.rotor_inflow_case import free_wake, inflow_model, state_space_wake
from mbrotor.io.section_file import read_section_table
from mbrotor.model.section_table import SectionTable
from mbrotor.rotor.autorotation import Aircraft
from mbrotor.rotor.autorotation_run import AutorotationRequest
from mbrotor.rotor.description import (
    RIGID_FORMULATIONS,
    BladeAero,
    ElasticBlade,
    FlightCondition,
    FreeSpeed,
    Governor,
    Placement,
    PrescribedSpeed,
    RigidBlade,
    RotorDesign,
)
from mbrotor.rotor.hinged_rotor import hinge_coordinate_problem
from mbrotor.rotor.hubs import HINGE_ORDERS, ArticulatedHub, HingelessHub
from mbrotor.rotor.trim import TrimOptions, TrimTargets
from mbrotor.rotor.trim_run import RotorAnalysis
from wake.rotor_wake import RotorWakeSettings
from wake.state_space import StateSpaceWakeSettings

_TOP = (
    "case",
    "rotor",
    "hub",
    "blade",
    "aircraft",
    "autorotation",
    "aero",
    "flight",
    "inflow",
    "controls",
    "trim",
    "analysis",
)
_TOP += ("output",)


@dataclass(frozen=True)
class RotorOutput:
    file: Path | None
    figures: bool
    m2cn_radius: float  # r/R of the M^2 Cn figures


@dataclass(frozen=True, eq=False)
class RotorCase:
    """Everything a rotor case file says, checked."""

    path: Path
    text: str
    name: str
    description: str
    design: RotorDesign
    flight: FlightCondition
    inflow: InflowModel | RotorWakeSettings | StateSpaceWakeSettings
    inflow_name: str
    controls: Controls
    targets: TrimTargets | None  # None: no [trim] table (march at the given controls)
    trim_options: TrimOptions
    analysis: RotorAnalysis
    output: RotorOutput
    aircraft: Aircraft | None = None  # [aircraft]: what an autorotation trim balances
    autorotation: AutorotationRequest | None = None  # [autorotation]: trim for autorotation

    @property
    def results_path(self) -> Path:
        return self.output.file or self.path.with_suffix(".h5")


def is_rotor_case(text: str) -> bool:
    """Whether case-file text is a rotor case (its top level holds ``[rotor]``); text that is
    not TOML is not (its reader says why)."""
    try:
        return "rotor" in tomllib.loads(text)
    except (ValueError, OverflowError, RecursionError):
        return False


def load_rotor_case(path) -> RotorCase:
    """Read and check a rotor case file and the files it names."""
    path = Path(path)
    return parse_rotor_case(read_case_text(path), path)


def parse_rotor_case(text: str, path) -> RotorCase:
    """Check the text of a rotor case; ``path`` names it and anchors relative file names."""
    path = Path(path)
    try:
        data = tomllib.loads(text)
    except (ValueError, OverflowError, RecursionError) as exc:
        raise CaseError(f"not valid TOML: {exc}", file=path) from None
    top = Table(data, "", path, _TOP, ("rotor", "blade", "aero", "flight", "analysis"))
    info = top.table("case", ("name", "description"), default=None)
    name, description = path.stem, ""
    if info is not None:
        name = info.string("name", name)
        description = info.string("description", "")
    flight, placement = _flight(top)
    design = _design(top, placement)
    inflow_name, inflow = inflow_model(top)
    controls = _controls(top)
    targets, trim_options = _trim(top)
    analysis = rotor_analysis(top)
    if analysis.linear_map is not None:
        check_linear_map(top, design, flight)
    if inflow_name == "free-wake":
        inflow = free_wake(top, design, analysis)
    elif inflow_name == "state-space-wake":
        inflow = state_space_wake(top, design, analysis)
    output = _output(top, design)
    aircraft = None
    a = top.table("aircraft", ("mass", "drag_area"), ("mass",), default=None)
    if a is not None:
        mass, drag = (
            a.number("mass", sign="positive"),
            a.number("drag_area", 0.0, sign="non-negative"),
        )
        aircraft = Aircraft(mass=mass, drag_area=drag)
    autorotation = autorotation_request(top, design, inflow_name)
    return RotorCase(
        path,
        text,
        name,
        description,
        design,
        flight,
        inflow,
        inflow_name,
        controls,
        targets,
        trim_options,
        analysis,
        output,
        aircraft,
        autorotation,
    )


HUB_KINDS = ("hingeless", "articulated")
_SHAFT_KEYS = ("shaft", "drive_inertia", "shaft_torque", "governor_kp", "governor_ki")
BLADE_MODELS = ("elastic", "rigid")
_HINGELESS_KEYS = ("pitch_bearing", "pitch_stiffness", "pitch_damping", "precone_deg")
_ARTICULATED_KEYS = ("flap_hinge", "lag_hinge", "order", "flap_spring", "flap_damping")
_ARTICULATED_KEYS += ("lag_spring", "lag_damper", "pitch_bearing", "pitch_stiffness")
_ARTICULATED_KEYS += ("pitch_damping", "precone_deg", "lag_damper_table")


def _design(top: Table, placement: Placement) -> RotorDesign:
    r = top.table(
        "rotor",
        ("blades", "radius", "speed", "hub") + _HINGELESS_KEYS + _SHAFT_KEYS,
        ("blades", "radius", "speed"),
    )
    radius = r.number("radius", sign="positive")
    kind = r.string("hub", "hingeless", choices=HUB_KINDS)
    hub = _hingeless_hub(r) if kind == "hingeless" else _articulated_hub(top, r)
    if hub.blade_start >= radius:
        raise r.error(
            f"the blade root (pitch bearing, {hub.blade_start:g} m) must lie inside the radius "
            f"{radius:g} m",
            r.key("pitch_bearing") if kind == "hingeless" else "hub",
        )
    if kind == "hingeless" and top.has("hub"):
        raise top.error("a [hub] table goes with [rotor] hub = 'articulated'", "hub")
    design = RotorDesign(
        n_blades=r.integer("blades", minimum=1, maximum=12),
        radius=radius,
        hub=hub,
        blade=_blade(top, radius - hub.blade_start),
        aero=_blade_aero(top, hub.blade_start, radius),
        shaft=_shaft(r),
        placement=placement,
    )
    if getattr(design.blade, "formulation", None) == "hinge-coordinates":
        problem = hinge_coordinate_problem(design)
        if problem is not None:
            key, message = problem
            raise top.error(f"{message} ([blade] formulation = 'hinge-coordinates')", key)
    return design


def _shaft(r: Table) -> PrescribedSpeed | FreeSpeed:
    """The rotor speed: prescribed (``speed``), or free (``shaft = "free"``: the speed is the
    start, with ``drive_inertia``, ``shaft_torque`` and an optional PI governor
    ``governor_kp``, ``governor_ki``; docs/case-format.md)."""
    speed = r.number("speed", sign="positive")
    kind = r.string("shaft", "prescribed", choices=("prescribed", "free"))
    if kind == "prescribed":
        for key in _SHAFT_KEYS[1:]:
            if r.has(key):
                raise r.error(f"{key!r} goes with shaft = 'free'", r.key(key))
        return PrescribedSpeed(speed)
    if not r.has("drive_inertia"):
        raise r.error("a free shaft needs 'drive_inertia' (kg m^2, > 0)", r.key("drive_inertia"))
    governor = None
    if r.has("governor_kp") or r.has("governor_ki"):
        if not r.has("governor_kp"):
            raise r.error("a governor needs 'governor_kp' (N m s/rad, > 0)", r.key("governor_kp"))
        governor = Governor(
            r.number("governor_kp", sign="positive"),
            r.number("governor_ki", 0.0, sign="non-negative"),
        )
    return FreeSpeed(
        speed,
        r.number("drive_inertia", sign="positive"),
        r.number("shaft_torque", 0.0),
        governor,
    )


def _hingeless_hub(r: Table) -> HingelessHub:
    """The pitch bearing's keys in [rotor] (docs/case-format.md)."""
    for key in ("pitch_bearing", "pitch_stiffness"):
        if not r.has(key):
            raise r.error(f"a hingeless hub needs {key!r}", r.key(key))
    return HingelessHub(
        pitch_bearing=r.number("pitch_bearing", sign="non-negative"),
        pitch_stiffness=r.number("pitch_stiffness", sign="positive"),
        pitch_damping=r.number("pitch_damping", 0.0, sign="non-negative"),
        precone=math.radians(r.number("precone_deg", 0.0, minimum=-20.0, maximum=20.0)),
    )


def _articulated_hub(top: Table, r: Table) -> ArticulatedHub:
    """The [hub] table of an articulated hub (docs/case-format.md)."""
    for key in _HINGELESS_KEYS:
        if r.has(key):
            raise r.error(f"with hub = 'articulated', {key!r} goes in [hub]", r.key(key))
    h = top.table("hub", _ARTICULATED_KEYS, ("flap_hinge", "lag_hinge"))
    radius = r.number("radius", sign="positive")
    hinges = {}
    for key in ("flap_hinge", "lag_hinge"):
        hinges[key] = h.number(key, sign="non-negative")
        if hinges[key] >= radius:
            raise h.error(f"the hinge must lie inside the radius {radius:g} m", h.key(key))
    order = h.string("order", "flap-lag", choices=HINGE_ORDERS)
    inner, outer = (
        ("flap_hinge", "lag_hinge") if order == "flap-lag" else ("lag_hinge", "flap_hinge")
    )
    if hinges[inner] > hinges[outer]:
        raise h.error(
            f"with order = {order!r} the {inner} ({hinges[inner]:g} m) must lie at or inboard "
            f"of the {outer} ({hinges[outer]:g} m)",
            h.key(inner),
        )
    bearing = None
    if h.has("pitch_bearing"):
        bearing = h.number("pitch_bearing", sign="non-negative")
        if bearing < hinges[outer]:
            raise h.error(
                f"the pitch bearing must lie at or outboard of the hinges ({hinges[outer]:g} m)",
                h.key("pitch_bearing"),
            )
    stiffness = h.number("pitch_stiffness", sign="positive") if h.has("pitch_stiffness") else None
    if stiffness is None and h.has("pitch_damping"):
        raise h.error("'pitch_damping' goes with 'pitch_stiffness'", h.key("pitch_damping"))
    return ArticulatedHub(
        flap_hinge=hinges["flap_hinge"],
        lag_hinge=hinges["lag_hinge"],
        pitch_bearing=bearing,
        order=order,
        flap_spring=h.number("flap_spring", 0.0, sign="non-negative"),
        flap_damping=h.number("flap_damping", 0.0, sign="non-negative"),
        lag_spring=h.number("lag_spring", 0.0, sign="non-negative"),
        lag_damper=h.number("lag_damper", 0.0, sign="non-negative"),
        lag_damper_table=_damper_table(top, h) if h.has("lag_damper_table") else None,
        pitch_stiffness=stiffness,
        pitch_damping=h.number("pitch_damping", 0.0, sign="non-negative"),
        precone=math.radians(h.number("precone_deg", 0.0, minimum=-20.0, maximum=20.0)),
    )


def _damper_table(top: Table, h: Table) -> DamperTable:
    """A CSV of the lag damper's torque against the hinge rate (columns ``rate_rad_s``,
    ``torque_Nm``; docs/case-format.md)."""
    path = h.path_value("lag_damper_table")
    key = h.key("lag_damper_table")
    curve = read_curve(path, ("rate_rad_s", "torque_Nm"), key, top.file)
    rate, torque = curve["rate_rad_s"], curve["torque_Nm"]
    for k in range(1, rate.size):
        if rate[k] <= rate[k - 1]:
            raise CaseError(
                "rate_rad_s must rise from row to row", file=path, line=curve["lines"][k]
            )
    for k in range(rate.size):
        if rate[k] * torque[k] < 0.0:
            raise CaseError(
                "a damper dissipates: torque_Nm must have the sign of rate_rad_s",
                file=path,
                line=curve["lines"][k],
            )
    return DamperTable(rate, torque)


def _blade(top: Table, length: float) -> ElasticBlade | RigidBlade:
    """[blade]: an elastic beam from a section table, or a rigid blade from its mass."""
    b = top.table(
        "blade",
        ("model", "sections", "mass", "elements", "order", "linear_twist_deg")
        + ("twist_zero_radius", "structural_damping", "formulation"),
        default=None,
    )
    if b is None:
        raise top.error("expected a [blade] table", "blade")
    model = b.string("model", "elastic", choices=BLADE_MODELS)
    twist = math.radians(b.number("linear_twist_deg", 0.0, minimum=-45.0, maximum=45.0))
    twist_zero = b.number("twist_zero_radius", 0.75, minimum=0.0, maximum=1.0)
    if model == "rigid":
        if b.has("structural_damping"):
            raise b.error("a rigid blade has no structural damping", b.key("structural_damping"))
        form = b.one_of("mass", "sections")
        if form is None:
            raise b.error("a rigid blade needs 'mass' (kg, uniform) or 'sections' (a table)")
        if form == "mass":
            mass = b.number("mass", sign="positive")
            ones = {k: 1.0 for k in ("EA", "GA2", "GA3", "GJ", "EI2", "EI3")}
            sections = SectionTable.from_constant_values(
                ones | {"m": mass / length}, f"<uniform rigid blade of {mass:g} kg>"
            )
        else:
            sections = _sections(top, b, length)
        return RigidBlade(
            sections=sections,
            n_elements=b.integer("elements", 2, minimum=1, maximum=200),
            order=b.integer("order", 3, minimum=1, maximum=3),
            twist=twist,
            twist_zero=twist_zero,
            formulation=b.string("formulation", "stiff-beam", choices=RIGID_FORMULATIONS),
        )
    if b.has("mass"):
        raise b.error(
            "'mass' goes with model = 'rigid' (an elastic blade takes 'sections')", b.key("mass")
        )
    if b.has("formulation"):
        raise b.error("'formulation' goes with model = 'rigid'", b.key("formulation"))
    if not b.has("sections"):
        raise b.error("an elastic blade needs 'sections'", b.key("sections"))
    return ElasticBlade(
        sections=_sections(top, b, length),
        n_elements=b.integer("elements", 10, minimum=1, maximum=200),
        order=b.integer("order", 3, minimum=1, maximum=3),
        twist=twist,
        twist_zero=twist_zero,
        structural_damping=b.number("structural_damping", 0.0, sign="non-negative", maximum=0.1),
    )


def _sections(top: Table, b: Table, length: float) -> SectionTable:
    sections = read_section_table(
        b.path_value("sections"), key=b.key("sections"), case_file=top.file
    )
    if not sections.uniform and sections.s[-1] < length * (1.0 - 1e-9):
        raise b.error(
            f"the table ends at s = {sections.s[-1]:g} m, short of the blade length "
            f"{length:g} m (radius - blade root)",
            b.key("sections"),
        )
    return sections


def _blade_aero(top: Table, bearing: float, radius: float) -> BladeAero:
    a = top.table(
        "aero",
        ("root_cutout", "chord", "stations", "quarter_chord_offset", "airfoil", "airfoils")
        + ("yawed_drag", "noncirculatory_pitch_rate", "unsteady"),
        ("root_cutout", "chord"),
    )
    cutout = a.number("root_cutout", sign="positive")
    if not bearing < cutout < radius:
        raise a.error(
            f"the root cutout must lie between the pitch bearing ({bearing:g} m) and the "
            f"radius ({radius:g} m)",
            a.key("root_cutout"),
        )
    form = a.one_of("airfoil", "airfoils")
    if form is None:
        raise a.error("give 'airfoil' (one for the whole span) or [[aero.airfoils]]")
    if form == "airfoil":
        airfoils = ((cutout, _airfoil(a, "airfoil")),)
    else:
        entries = a.tables("airfoils", ("from_radius", "table"), ("from_radius", "table"))
        if not entries:
            raise a.error("expected at least one [[aero.airfoils]] entry", a.key("airfoils"))
        airfoils = tuple(
            (t.number("from_radius", sign="non-negative"), _airfoil(t, "table")) for t in entries
        )
        starts = [r for r, _ in airfoils]
        if any(b <= a_ for a_, b in zip(starts, starts[1:], strict=False)):
            raise a.error("from_radius must increase from entry to entry", a.key("airfoils"))
        if starts[0] > cutout:
            raise a.error(
                f"the first airfoil must start at or inboard of the root cutout {cutout:g} m",
                a.key("airfoils") + "[0].from_radius",
            )
    unsteady = a.string("unsteady", "none", choices=("none", "leishman-beddoes"))
    if unsteady != "none" and a.boolean("noncirculatory_pitch_rate", False):
        raise a.error(
            "noncirculatory_pitch_rate and unsteady = 'leishman-beddoes' both add the pitch-rate "
            "impulsive load: use one",
            a.key("unsteady"),
        )
    return BladeAero(
        unsteady=LeishmanBeddoes() if unsteady == "leishman-beddoes" else None,
        root_cutout=cutout,
        chord=a.number("chord", sign="positive"),
        airfoils=airfoils,
        stations=a.integer("stations", 31, minimum=1, maximum=500),
        quarter_chord_offset=a.number("quarter_chord_offset", 0.0),
        yawed_drag=a.boolean("yawed_drag", False),
        noncirculatory_pitch_rate=a.boolean("noncirculatory_pitch_rate", False),
    )


def _airfoil(t: Table, key: str) -> Airfoil:
    """A shipped table by name ('naca23012', 'naca0012', 'naca4412': the project's own,
    aero/airfoil_model.py), 'thin' (cl = 2 pi alpha) or a C-81 file."""
    value = t.string(key)
    if value in SHIPPED_AIRFOILS:
        return read_c81(shipped_table_path(value))
    if value == "thin":
        return LinearAirfoil()
    path = t.path_value(key)
    try:
        return read_c81(path)
    except FileNotFoundError:
        raise t.error(f"C-81 table not found: {path}", t.key(key)) from None
    except C81FormatError as exc:
        raise t.error(f"bad C-81 table: {exc}", t.key(key)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise t.error(f"cannot read the C-81 table {path}: {exc}", t.key(key)) from None


def _flight(top: Table) -> tuple[FlightCondition, Placement]:
    """The flight condition, and the rotor's placement in the flight frame (the shaft tilt)."""
    f = top.table(
        "flight",
        ("wind_speed", "shaft_tilt_deg", "density", "speed_of_sound", "gusts"),
        ("density", "speed_of_sound"),
    )
    air = AirData(f.number("density", sign="positive"), f.number("speed_of_sound", sign="positive"))
    wind = f.number("wind_speed", 0.0, sign="non-negative")
    flight = FlightCondition(wind_speed=wind, air=air, gusts=gusts(top, f))
    tilt = math.radians(f.number("shaft_tilt_deg", 0.0, minimum=-90.0, maximum=90.0))
    return flight, Placement(shaft_tilt=tilt)


def _controls(top: Table) -> Controls:
    t = top.table("controls", ("theta0_deg", "theta1c_deg", "theta1s_deg", "hhc"), default=None)
    if t is None:
        return Controls()
    harmonics = {}
    for h in t.tables(
        "hhc", ("harmonic", "amplitude_deg", "phase_deg", "cos_deg", "sin_deg"), ("harmonic",)
    ):
        n = h.integer("harmonic", minimum=2, maximum=24)
        if n in harmonics:
            raise h.error(f"harmonic {n} is given twice", h.key("harmonic"))
        form = h.one_of("amplitude_deg", "cos_deg")
        if form == "amplitude_deg":
            for key in ("cos_deg", "sin_deg"):
                if h.has(key):
                    raise h.error(f"{key!r} does not go with amplitude_deg/phase_deg", h.key(key))
            amplitude = math.radians(h.number("amplitude_deg", sign="non-negative"))
            phase = math.radians(h.number("phase_deg"))  # theta_n cos(n psi - phi_n)
            harmonics.update([Controls.amplitude_phase(n, amplitude, phase)])
        elif form == "cos_deg":
            if h.has("phase_deg"):
                raise h.error("'phase_deg' goes with amplitude_deg", h.key("phase_deg"))
            harmonics[n] = (
                math.radians(h.number("cos_deg")),
                math.radians(h.number("sin_deg", 0.0)),
            )
        else:
            raise h.error("give amplitude_deg and phase_deg, or cos_deg and sin_deg")
    return Controls(
        math.radians(t.number("theta0_deg", 0.0, minimum=-45.0, maximum=45.0)),
        math.radians(t.number("theta1c_deg", 0.0, minimum=-45.0, maximum=45.0)),
        math.radians(t.number("theta1s_deg", 0.0, minimum=-45.0, maximum=45.0)),
        harmonics,
    )


def _trim(top: Table):
    keys = ("thrust", "roll_moment", "pitch_moment", "thrust_tol", "moment_tol", "periodic_tol")
    keys += ("max_revolutions", "gain", "revolutions_per_update", "max_change_deg", "fd_step_deg")
    t = top.table("trim", keys, ("thrust",), default=None)
    if t is None:
        return None, TrimOptions()
    targets = TrimTargets(
        t.number("thrust", sign="positive"),
        t.number("roll_moment", 0.0),
        t.number("pitch_moment", 0.0),
    )
    d = TrimOptions()
    options = TrimOptions(
        thrust_tol=t.number("thrust_tol", d.thrust_tol, sign="positive", maximum=0.5),
        moment_tol=t.number("moment_tol", d.moment_tol, sign="positive"),
        periodic_tol=t.number("periodic_tol", d.periodic_tol, sign="positive", maximum=0.5),
        max_revolutions=t.integer("max_revolutions", 80, minimum=10, maximum=10000),
        fd_step=math.radians(
            t.number("fd_step_deg", math.degrees(d.fd_step), sign="positive", maximum=5.0)
        ),
        gain=t.number("gain", d.gain, sign="positive", maximum=1.0),
        max_change=math.radians(
            t.number("max_change_deg", math.degrees(d.max_change), sign="positive", maximum=10.0)
        ),
        revolutions_per_update=t.integer(
            "revolutions_per_update", d.revolutions_per_update, minimum=1, maximum=20
        ),
    )
    return targets, options


def _output(top: Table, design: RotorDesign) -> RotorOutput:
    t = top.table("output", ("file", "figures", "m2cn_radius"), default=None)
    if t is None:
        return RotorOutput(None, True, 0.87)
    file = None
    if t.has("file"):
        file = t.path_value("file")
        if file.name.endswith(PARTIAL_SUFFIX):
            raise t.error(f"give the final name, not the {PARTIAL_SUFFIX} one", t.key("file"))
    cutout = design.aero.root_cutout / design.radius
    radius = t.number("m2cn_radius", 0.87, minimum=cutout, maximum=1.0)
    return RotorOutput(file, t.boolean("figures", True), radius)

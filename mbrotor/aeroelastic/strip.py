"""Strip-theory aerodynamic loads on a beam, inside the structural Newton iteration.

:class:`StripAero` is a :class:`mbrotor.model.system.BeamLoad`. At every residual evaluation it
interpolates the beam's configuration and motion to its stations
(:mod:`mbrotor.aeroelastic.stations`), asks :func:`aero.sections.section_loads` for the
quasi-steady section loads in the air velocity the inflow gives there, and returns them to
the beam's nodes as work-consistent loads. Because the loads are part of the residual, the
aerodynamic damping and stiffness are implicit in the time step.

Jacobians, for the iteration matrix only (the residual is exact; a Newton iteration with an
approximate matrix converges to the same solution): per station, the 6 x 12 derivative of
the station load (force, moment) with respect to its kinematics (position, frame rotation,
velocity, angular velocity). By default (``jacobian="analytic"``) it is the exact chain rule
of :func:`aero.sections.section_loads_and_jacobian` (docs/theory/section_jacobian.md), the
air velocity's gradient in position by forward differences of the air velocity alone (three
shifted copies of the stations in the same air-velocity call). ``jacobian="forward"`` (or
``"central"``, the old ``central_differences=True``) differentiates the whole section-load
evaluation instead, the 12 (24) perturbed copies of all stations in one evaluation; the
unsteady sections always use these copies (``"forward"`` unless ``"central"``). Then the
chain rule through the interpolation (precomputed station-to-element matrices), with a
station's rotation perturbation taken as sum_a N_a dpsi_a (exact to first order in the
element's relative rotations):

    df_a/dq_b = sum_s w_s N_a(xi_s) N_b(xi_s) dF_s/dk_s,   k_s = (x, theta, v, omega).

Unsteady sections (optional, ``unsteady=`` :class:`UnsteadySettings`; default None: the
quasi-steady loads above, unchanged): the Leishman-Beddoes states of the stations
(:mod:`mbrotor.aeroelastic.unsteady_sections`, docs/theory/unsteady_coupling.md). Each
evaluation reads the C-81 table at the model's effective angle alpha_E instead of the
3/4-chord angle, the lift and drag resolved about the effective flow direction (the air
velocity turned about e1 by alpha_E - alpha_34 before :func:`aero.sections.section_loads`,
(UC-5)), and adds the impulsive normal force q c C_N^I (along e3, at the quarter chord) and
moment q c^2 C_M^I (UC-6). The response is a pure function of the committed state and the
trial kinematics, so the finite-difference copies of the Jacobian see the same state. The
state is committed once per accepted step (:meth:`StripAeroGroup.commit`), settled at the
start (:meth:`StripAeroGroup.settle`); before it is settled the loads are quasi-steady.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from aero.airfoil import Airfoil
from aero.sections import AirData, SectionLoads, section_loads, section_loads_and_jacobian
from elements.rotation import vectorized
from mbrotor.aeroelastic.stations import (
    BeamStations,
    StationKinematics,
    element_loads,
    stacked_kinematics,
    station_kinematics,
)
from mbrotor.aeroelastic.unsteady_sections import (
    SectionInputs,
    SectionResponse,
    UnsteadySections,
    UnsteadySettings,
    section_inputs,
)
from mbrotor.model.system import Model, Motion, State

#: air velocity (free stream plus induced, inertial frame, m/s) at station positions (n, 3)
AirVelocity = Callable[[np.ndarray, float], np.ndarray]


@dataclass(frozen=True)
class BladeAirloads:
    """The section loads of one blade at one configuration: the blade, its stations'
    kinematics and the loads per span there. What the inflow, the wake and the records
    take from a converged step (passed explicitly, never read back from a residual).
    ``inputs``: the unsteady model's inputs there (None without the model), what
    :meth:`StripAeroGroup.commit` commits."""

    blade: StripAero
    kinematics: StationKinematics
    loads: SectionLoads
    inputs: SectionInputs | None = None


@dataclass(frozen=True)
class SectionGeometry:
    """Per-station chord (m), quarter-chord offset from the reference line along e2 (m,
    positive toward the leading edge), and the airfoil of each station."""

    chord: np.ndarray
    offset: np.ndarray
    airfoils: Sequence[Airfoil]
    airfoil_index: np.ndarray | None = None


class _UnsteadyStates:
    """settle/commit/snapshot/restore of the ``unsteady`` sections of a strip or a group
    (module text); each does nothing without the model."""

    unsteady: UnsteadySections | None

    def settle(self, airloads: Sequence[BladeAirloads], time: float) -> None:
        """Unsteady states steady at ``airloads`` (one per blade, as ``airloads()`` gives
        them) at ``time``."""
        if self.unsteady is not None:
            self.unsteady.settle(_stacked_inputs(airloads), time)

    def commit(self, airloads: Sequence[BladeAirloads], time: float) -> None:
        """Commit the unsteady states once per accepted step, at its ``airloads`` (those of
        the converged configuration at ``time``)."""
        if self.unsteady is not None:
            self.unsteady.commit(_stacked_inputs(airloads), time)

    def snapshot(self):
        """The committed unsteady state (None without the model)."""
        return None if self.unsteady is None else self.unsteady.snapshot()

    def restore(self, snap) -> None:
        if self.unsteady is not None:
            self.unsteady.restore(snap)


class StripAero(_UnsteadyStates):
    """Strip theory on one beam's stations, quasi-steady or with unsteady sections (see the
    module text)."""

    def __init__(
        self,
        beam: int,
        stations: BeamStations,
        geometry: SectionGeometry,
        air: AirData,
        air_velocity: AirVelocity,
        *,
        unsteady: UnsteadySettings | None = None,
        **options,
    ):
        n = len(stations)
        for name in ("chord", "offset"):
            value = np.asarray(getattr(geometry, name), float)
            if value.shape != (n,) or not np.all(np.isfinite(value)):
                raise ValueError(f"section {name} must be {n} finite numbers, one per station")
        if np.any(np.asarray(geometry.chord) <= 0):
            raise ValueError("section chord must be positive at every station")
        self.beam = beam
        self.stations = stations
        self.geometry = geometry
        self.air = air
        self.air_velocity = air_velocity
        central = bool(options.pop("central_differences", False))
        self.jacobian = options.pop("jacobian", "central" if central else "analytic")
        if self.jacobian not in JACOBIANS:
            raise ValueError(f"jacobian must be one of {JACOBIANS}, got {self.jacobian!r}")
        self.options = options  # yawed_drag, noncirculatory_pitch_rate of section_loads
        self.unsteady_settings: UnsteadySettings | None = None
        self.unsteady: UnsteadySections | None = None  # this blade's own, used alone
        self.use_unsteady(unsteady)

    @property
    def central(self) -> bool:
        """Central differences for the Jacobian (setting False restores the analytic one)."""
        return self.jacobian == "central"

    @central.setter
    def central(self, value: bool) -> None:
        self.jacobian = "central" if value else "analytic"

    def use_unsteady(self, settings: UnsteadySettings | None) -> None:
        """Unsteady sections with ``settings`` (unsettled), or none (quasi-steady)."""
        _check_unsteady(settings, self.options)
        self.unsteady_settings = settings
        self.unsteady = (
            None if settings is None else UnsteadySections(settings, self.geometry.chord)
        )

    def loads(self, kin: StationKinematics, time: float, copies: int = 1) -> SectionLoads:
        """Section loads per span at the stations for given kinematics (:func:`strip_loads`)."""
        return strip_loads(self, self.geometry, kin, time, copies, self.unsteady)

    def airloads(self, model: Model, state: State, motion: Motion, time: float) -> BladeAirloads:
        """The blade's section loads at a configuration (no side effects)."""
        return self.airloads_of(station_kinematics(model, self.stations, state, motion), time)

    def airloads_of(self, kin: StationKinematics, time: float) -> BladeAirloads:
        """The blade's section loads for given station kinematics (no side effects)."""
        loads, inputs = strip_evaluation(self, self.geometry, kin, time, 1, self.unsteady)
        return BladeAirloads(self, kin, loads, inputs)

    def element_terms(self, model: Model, state: State, motion: Motion, time: float, tangent):
        """Element load blocks (ne, 6 nn) and, with ``tangent``, df/dq and df/dv
        (docs/theory/coupling.md (CP-2), (CP-3))."""
        kin = station_kinematics(model, self.stations, state, motion)
        per_span, jac = strip_terms(self, self.geometry, kin, time, self.unsteady, tangent)
        return self.assemble(model, per_span, jac)

    def assemble(self, model: Model, per_span: np.ndarray, jac: np.ndarray | None):
        """Element blocks of station loads per span (n, 6) and, given their kinematic
        Jacobian (n, 6, 12), df/dq and df/dv (module text; docs/theory/coupling.md (CP-2),
        (CP-3); :func:`mbrotor.aeroelastic.stations.element_loads`)."""
        ne = model.beams[self.beam].n_elements
        return element_loads([self.stations], [ne], per_span, jac)[0]


#: the Jacobian of the station loads: exact chain rule, or differences of whole evaluations
JACOBIANS = ("analytic", "forward", "central")


def strip_terms(
    blade: StripAero,
    geometry: SectionGeometry,
    kin: StationKinematics,
    time: float,
    unsteady: UnsteadySections | None,
    tangent: bool,
):
    """Station loads per span (n, 6) and, with ``tangent``, their kinematic Jacobian
    (n, 6, 12) as ``blade.jacobian`` says (module text), else None."""
    if tangent and blade.jacobian == "analytic" and unsteady is None:
        sl, jac = strip_loads_and_jacobian(blade, geometry, kin, time)
        return np.concatenate([sl.force, sl.moment_vector], axis=1), jac
    sl = strip_loads(blade, geometry, kin, time, 1, unsteady)
    per_span = np.concatenate([sl.force, sl.moment_vector], axis=1)
    if not tangent:
        return per_span, None
    jac = kinematic_jacobian(
        lambda k, copies: strip_loads(blade, geometry, k, time, copies, unsteady),
        kin,
        per_span,
        blade.jacobian == "central",
    )
    return per_span, jac


def strip_loads_and_jacobian(
    blade: StripAero, geometry: SectionGeometry, kin: StationKinematics, time: float
) -> tuple[SectionLoads, np.ndarray]:
    """Quasi-steady section loads and their exact kinematic Jacobian (n, 6, 12)
    (:func:`aero.sections.section_loads_and_jacobian`); the air velocity's gradient
    d u_air/d x by forward differences, with the position step of
    :func:`kinematic_jacobian`, all shifted copies in one air-velocity call with the
    stations themselves."""
    n = kin.position.shape[0]
    h = 1e-6 * max(float(np.max(np.abs(kin.position), initial=0.0)), 1.0)
    shifted = [kin.position] + [kin.position + h * axis for axis in np.eye(3)]
    air = blade.air_velocity(np.concatenate(shifted), time)
    base = air[:n]
    gradient = np.transpose((air[n:].reshape(3, n, 3) - base) / h, (1, 2, 0))  # [s, i, j]
    return _sections(blade, kin, base, gradient, *_section_arguments(geometry, 1))


def kinematic_jacobian(loads, kin: StationKinematics, base: np.ndarray, central: bool = False):
    """d(load per span)/d(x, theta, v, omega) per station, (n, 6, 12) (docs/theory/coupling.md
    (CP-3)), by forward differences
    (the matrix only needs a few digits; central ones with ``central``), every perturbed copy
    of the stations in one evaluation ``loads(stacked kinematics, copies) -> SectionLoads``;
    ``base`` holds the loads at ``kin`` (n, 6)."""
    n = kin.position.shape[0]
    size = max(float(np.max(np.abs(kin.position))), 1.0)
    speed = max(float(np.max(np.abs(kin.velocity))), 1.0)
    spin = max(float(np.max(np.abs(kin.angular_velocity))), 1.0)
    h = np.repeat(np.array([1e-6 * size, 1e-6, 1e-6 * speed, 1e-6 * spin]), 3)  # (12,)
    signs = (1.0, -1.0) if central else (1.0,)
    variants = [_perturbed(kin, k // 3, k % 3, sign * h[k]) for sign in signs for k in range(12)]
    stacked = StationKinematics(
        *(np.concatenate([getattr(v, f) for v in variants]) for f in _KINEMATIC_FIELDS)
    )
    out = loads(stacked, len(variants))
    values = np.concatenate([out.force, out.moment_vector], axis=1).reshape(-1, 12, n, 6)
    if central:
        diff = (values[0] - values[1]) / (2.0 * h[:, None, None])
    else:
        diff = (values[0] - base[None]) / h[:, None, None]
    return np.transpose(diff, (1, 2, 0))  # (n, 6, 12)


_KINEMATIC_FIELDS = ("position", "frame", "velocity", "angular_velocity")


class StripAeroGroup(_UnsteadyStates):
    """Strip aerodynamics of several beams (a rotor's blades) evaluated together: per
    residual one section-load and one air-velocity evaluation for all their stations, per
    matrix one for all their perturbed copies (the per-call overhead of the section and
    inflow models then counts once, not once per blade). Add it with
    :meth:`mbrotor.model.system.Model.add_load_group` instead of adding the blades one by
    one. :meth:`airloads` gives each blade's loads as if it had been evaluated alone."""

    def __init__(self, blades: Sequence[StripAero]):
        blades = list(blades)
        if not blades:
            raise ValueError("a strip-aero group needs at least one blade")
        first = blades[0]
        for b in blades[1:]:
            same = (
                b.air == first.air
                and b.air_velocity == first.air_velocity
                and b.options == first.options
                and b.jacobian == first.jacobian
                and b.unsteady_settings == first.unsteady_settings
                and list(b.geometry.airfoils) == list(first.geometry.airfoils)
                and (b.geometry.airfoil_index is None) == (first.geometry.airfoil_index is None)
            )
            if not same:
                raise ValueError(
                    "grouped blades need the same air, air velocity, options, airfoils and "
                    "unsteady settings"
                )
        self.blades = blades
        self.beams = tuple(b.beam for b in blades)
        self.sizes = [len(b.stations) for b in blades]
        g = [b.geometry for b in blades]
        index = None if g[0].airfoil_index is None else np.concatenate([x.airfoil_index for x in g])
        self.geometry = SectionGeometry(
            np.concatenate([x.chord for x in g]),
            np.concatenate([x.offset for x in g]),
            g[0].airfoils,
            index,
        )
        self.unsteady: UnsteadySections | None = None  # all blades' stations stacked
        self.use_unsteady(first.unsteady_settings)

    def use_unsteady(self, settings: UnsteadySettings | None) -> None:
        """Unsteady sections with ``settings`` on every blade (unsettled), or none."""
        for blade in self.blades:
            blade.use_unsteady(settings)
        self.unsteady = (
            None if settings is None else UnsteadySections(settings, self.geometry.chord)
        )

    def _evaluate(self, model: Model, state: State, motion: Motion, time: float):
        """Every blade's station kinematics, all stations stacked, their loads and inputs."""
        kin = stacked_kinematics(model, [b.stations for b in self.blades], state, motion)
        kins = [
            StationKinematics(*(getattr(kin, f)[part] for f in _KINEMATIC_FIELDS))
            for part in self._parts()
        ]
        loads, inputs = strip_evaluation(self.blades[0], self.geometry, kin, time, 1, self.unsteady)
        return kins, kin, loads, inputs

    def _parts(self):
        start = 0
        for size in self.sizes:
            yield slice(start, start + size)
            start += size

    def airloads(self, model: Model, state: State, motion: Motion, time: float):
        """Per blade, its :class:`BladeAirloads` at a configuration, from one evaluation of
        all stations (no side effects)."""
        kins, _, sl, inputs = self._evaluate(model, state, motion, time)
        return [
            BladeAirloads(
                blade,
                k,
                SectionLoads(**{f.name: getattr(sl, f.name)[part] for f in fields(sl)}),
                None if inputs is None else inputs.part(part),
            )
            for blade, k, part in zip(self.blades, kins, self._parts(), strict=True)
        ]

    def beam_terms(self, model: Model, state: State, motion: Motion, time: float, tangent):
        """Per beam of ``beams``, (f, df/dq, df/dv) as :meth:`StripAero.element_terms`."""
        kin = stacked_kinematics(model, [b.stations for b in self.blades], state, motion)
        per_span, jac = strip_terms(
            self.blades[0], self.geometry, kin, time, self.unsteady, tangent
        )
        stations = [b.stations for b in self.blades]
        n_elements = [model.beams[b].n_elements for b in self.beams]
        if len({st.shape.shape[1] for st in stations}) == 1:  # one element order: one pass
            return element_loads(stations, n_elements, per_span, jac)
        return [
            blade.assemble(model, per_span[part], None if jac is None else jac[part])
            for blade, part in zip(self.blades, self._parts(), strict=True)
        ]


def strip_loads(
    blade: StripAero,
    geometry: SectionGeometry,
    kin: StationKinematics,
    time,
    copies: int = 1,
    unsteady: UnsteadySections | None = None,
) -> SectionLoads:
    """Section loads per span of stations with ``geometry`` in the air, air velocity and
    options of ``blade``; ``copies`` > 1 for kinematics that stack that many variants of the
    stations (copy-major); ``unsteady`` the stations' unsteady sections (module text)."""
    return strip_evaluation(blade, geometry, kin, time, copies, unsteady)[0]


def strip_evaluation(
    blade: StripAero,
    geometry: SectionGeometry,
    kin: StationKinematics,
    time,
    copies: int = 1,
    unsteady: UnsteadySections | None = None,
) -> tuple[SectionLoads, SectionInputs | None]:
    """:func:`strip_loads` and the unsteady model's inputs at the stations (None without
    the model)."""
    airfoil, index, chord, offset = _section_arguments(geometry, copies)
    air_velocity = blade.air_velocity(kin.position, time)
    inputs = response = None
    if unsteady is not None:
        inputs = section_inputs(
            unsteady.settings, kin, air_velocity, chord, offset, blade.air.speed_of_sound
        )
        response = unsteady.evaluate(inputs, time)
        if response is not None:
            air_velocity = _effective_air_velocity(kin.frame, air_velocity, inputs, response)
    loads = _sections(blade, kin, air_velocity, None, airfoil, index, chord, offset)[0]
    if response is not None:
        loads = _with_impulsive(loads, kin.frame, chord, offset, blade.air, response)
    return loads, inputs


def _sections(blade, kin, air_velocity, gradient, airfoil, index, chord, offset):
    """(section_loads, None) at the stations in ``air_velocity``, or with the air
    velocity's ``gradient`` (section_loads_and_jacobian), in the blade's air and options."""
    args = (kin.frame, kin.velocity, kin.angular_velocity, air_velocity)
    # the interpolated kinematics are finite and orthonormal: no validation
    options = dict(airfoil_index=index, validate=False, **blade.options)
    if gradient is None:
        return section_loads(*args, chord, offset, airfoil, blade.air, **options), None
    return section_loads_and_jacobian(*args, gradient, chord, offset, airfoil, blade.air, **options)


def _section_arguments(g: SectionGeometry, copies: int):
    """(airfoil or airfoils, airfoil index, chord, offset) of ``copies`` stacked copies of
    the stations, as :func:`aero.sections.section_loads` takes them."""
    airfoil = g.airfoils[0] if g.airfoil_index is None else list(g.airfoils)
    index = g.airfoil_index
    chord, offset = np.asarray(g.chord, float), np.asarray(g.offset, float)
    if copies > 1:
        chord, offset = np.tile(chord, copies), np.tile(offset, copies)
        index = None if index is None else np.tile(index, copies)
    return airfoil, index, chord, offset


def _effective_air_velocity(frame, air_velocity, inputs: SectionInputs, response: SectionResponse):
    """The air velocity whose 3/4-chord relative velocity is w turned about e1 by
    delta = alpha_E - alpha_34 (UC-5): speed, Mach number and w1 unchanged, the angle
    alpha_E, (-w2', w3') = R(delta) (-w2, w3)."""
    delta = response.alpha_effective - inputs.alpha_34
    w2, w3 = inputs.chordwise, inputs.normal
    s, c1 = np.sin(delta), -2.0 * np.sin(0.5 * delta) ** 2  # c1 = cos(delta) - 1
    d2, d3 = w2 * c1 + w3 * s, w3 * c1 - w2 * s
    return air_velocity + d2[:, None] * frame[:, :, 1] + d3[:, None] * frame[:, :, 2]


def _with_impulsive(loads: SectionLoads, frame, chord, offset, air: AirData, response):
    """The impulsive normal force q c C_N^I along e3 at the quarter chord and moment
    q c^2 C_M^I added (UC-6); lift and drag take dF_n resolved about the flow direction
    (e3 = cos(alpha) l + sin(alpha) u), so the chordwise force is unchanged."""
    qc = loads.dynamic_pressure * chord
    dfn, dm = qc * response.cn_impulsive, qc * chord * response.cm_impulsive
    normal, moment = loads.normal_force + dfn, loads.moment + dm
    half_rho_a2c = 0.5 * air.density * air.speed_of_sound**2 * chord
    return replace(
        loads,
        lift=loads.lift + dfn * np.cos(loads.alpha),
        drag=loads.drag + dfn * np.sin(loads.alpha),
        moment=moment,
        normal_force=normal,
        force=loads.force + dfn[:, None] * frame[:, :, 2],
        moment_vector=loads.moment_vector + (dm + offset * dfn)[:, None] * frame[:, :, 0],
        m2cn=normal / half_rho_a2c,  # docs/conventions.md
        m2cm=moment / (half_rho_a2c * chord),
    )


def _check_unsteady(settings: UnsteadySettings | None, options: dict) -> None:
    if settings is None:
        return
    if not isinstance(settings, UnsteadySettings):
        raise ValueError(f"unsteady must be UnsteadySettings or None, got {settings!r}")
    if options.get("noncirculatory_pitch_rate"):
        raise ValueError(
            "noncirculatory_pitch_rate and unsteady sections both add a pitch-rate impulsive "
            "load: use one of them"
        )


def _stacked_inputs(airloads: Sequence[BladeAirloads]) -> SectionInputs:
    airloads = list(airloads)
    if any(a.inputs is None for a in airloads):
        raise ValueError(
            "airloads without unsteady inputs: evaluate them with the unsteady model on"
        )
    return SectionInputs.stacked(a.inputs for a in airloads)


def _perturbed(kin: StationKinematics, group: int, axis: int, h: float) -> StationKinematics:
    """Kinematics with position, frame (spatial rotation), velocity or omega (``group`` 0-3)
    moved by h along ``axis`` at every station."""
    position, frame, velocity, omega = kin.position, kin.frame, kin.velocity, kin.angular_velocity
    delta = np.zeros_like(position)
    delta[:, axis] = h
    if group == 0:
        position = position + delta
    elif group == 1:
        turn = vectorized.wm_rotation_tensor(vectorized.wm_from_rotation_vector(delta))
        frame = np.einsum("sij,sjk->sik", turn, frame)
    elif group == 2:
        velocity = velocity + delta
    else:
        omega = omega + delta
    return StationKinematics(position, frame, velocity, omega)


def uniform_inflow(free_stream, induced) -> AirVelocity:
    """Air velocity = free stream + a uniform induced velocity (both inertial 3-vectors, m/s)."""
    total = np.asarray(free_stream, float) + np.asarray(induced, float)

    def air_velocity(position: np.ndarray, time: float) -> np.ndarray:
        return np.broadcast_to(total, position.shape).copy()

    return air_velocity

"""What a rotor is, described, not coded (docs/theory/rotor.md): the hub kind
(:mod:`mbrotor.rotor.hubs`), the elastic blades, their lifting line, the rotor's speed, its
placement in the flight frame, and the flight condition. :func:`mbrotor.rotor.builder.build_rotor`
turns a :class:`RotorDesign` and a :class:`FlightCondition` into a model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aero.airfoil import Airfoil
from aero.sections import AirData
from aero.unsteady import LeishmanBeddoes
from mbrotor.model.section_table import SectionTable
from mbrotor.model.system import Drive
from mbrotor.rotor.hubs import Hub

SHAFT_AXIS = np.array([0.0, 0.0, 1.0])  # +z of the hub frame H (docs/conventions.md)


@dataclass(frozen=True)
class ElasticBlade:
    """A straight geometrically exact beam from the hub's ``blade_start`` to the tip:
    ``n_elements`` Lagrange elements of ``order``; ``sections`` by arclength from the blade
    root (the table's ``twist`` column at the nodes, plus an extra linear ``twist`` in rad
    per radius, zero at ``twist_zero`` R); ``structural_damping`` the strain-rate
    coefficient mu (s) of :func:`elements.beam.beam_damping` (zeta = mu omega / 2)."""

    sections: SectionTable
    n_elements: int = 10
    order: int = 3
    twist: float = 0.0
    twist_zero: float = 0.75
    structural_damping: float = 0.0

    def sections_for(self, length: float, omega: float) -> SectionTable:
        """The section table the beam takes (the blade's own)."""
        return self.sections


#: First elastic frequency of a rigid blade's stiff beam, in multiples of the rotor speed.
RIGID_FREQUENCY_RATIO = 100.0
#: how a rigid blade is marched: a stiff beam in the multibody model, or hinge angles
RIGID_FORMULATIONS = ("stiff-beam", "hinge-coordinates")


@dataclass(frozen=True)
class RigidBlade:
    """A rigid blade: the mass properties of ``sections`` (its stiffness columns ignored) on a
    beam made so stiff that its first elastic frequency is ``frequency_ratio`` times the rotor
    speed (:meth:`sections_for`), with ``n_elements`` elements of ``order``. A cubic element
    integrates the inertia of a uniform or linearly tapered blade exactly, so the hinged
    rigid-blade dynamics come out of the same code as the elastic blade's; the elastic
    modes, 1e4 times stiffer than the rotor's centrifugal stiffness, are damped by the
    integrator's numerical dissipation (docs/theory/rotor.md, "Rigid blades").

    ``formulation`` = "hinge-coordinates" marches the same blade as one rigid body in its hinge
    angles instead (:class:`mbrotor.rotor.hinged_rotor.HingedRotor`, docs/theory/hinged_blade.md):
    the same equations, exact in the step limit, a few hundred times fewer unknowns; the
    beam model is still built (fan plots, linearization use it)."""

    sections: SectionTable
    n_elements: int = 2
    order: int = 3
    twist: float = 0.0
    twist_zero: float = 0.75
    frequency_ratio: float = RIGID_FREQUENCY_RATIO
    structural_damping: float = 0.0
    formulation: str = "stiff-beam"

    def __post_init__(self):
        if self.formulation not in RIGID_FORMULATIONS:
            raise ValueError(
                f"a rigid blade's formulation is one of {RIGID_FORMULATIONS}, got "
                f"{self.formulation!r}"
            )

    def sections_for(self, length: float, omega: float) -> SectionTable:
        """The mass columns of ``sections`` with the stiffness of a uniform cantilever of
        ``length`` whose first bending (omega_1 = 1.875^2 sqrt(EI / m L^4)), axial
        ((pi / 2) sqrt(EA / m) / L) and torsional ((pi / 2) sqrt(GJ / i) / L, GJ at least
        EI) frequencies are ``frequency_ratio`` omega, for the heaviest section (Blevins,
        *Formulas for Natural Frequency and Mode Shape*, 1979, tables 8-1 and 8-19)."""
        w = self.frequency_ratio * omega
        values = self.sections.values
        m = float(np.max(values["m"]))
        polar = float(np.max(values["i22"] + values["i33"]))
        bending = m * length**4 * (w / 1.875104**2) ** 2
        axial = m * (2.0 * w * length / math.pi) ** 2
        # torsion at least as stiff as bending: a blade without pitch inertia would else be
        # soft in torsion under the section moments, whatever its torsional frequency
        torsion = max(polar * (2.0 * w * length / math.pi) ** 2, bending)
        stiff = {"EA": axial, "GA2": axial, "GA3": axial, "GJ": torsion}
        stiff |= {"EI2": bending, "EI3": bending}
        columns = {k: (np.full_like(v, stiff[k]) if k in stiff else v) for k, v in values.items()}
        return SectionTable(self.sections.path, self.sections.s, columns, self.sections.lines)


@dataclass(frozen=True)
class BladeAero:
    """Lifting line of a blade: cutout radius, chord and quarter-chord offset (m, toward the
    leading edge), station count, airfoils as (start radius m, airfoil), options of
    :func:`aero.sections.section_loads`, and the unsteady section model (Leishman-Beddoes,
    docs/theory/unsteady_coupling.md) or None."""

    root_cutout: float
    chord: float
    airfoils: tuple[tuple[float, Airfoil], ...]
    stations: int = 31
    quarter_chord_offset: float = 0.0
    yawed_drag: bool = False
    noncirculatory_pitch_rate: bool = False
    unsteady: LeishmanBeddoes | None = None  # Leishman-Beddoes constants; None: quasi-steady


@dataclass(frozen=True)
class PrescribedSpeed:
    """The hub node driven about the shaft at the constant speed ``omega`` (rad/s)."""

    omega: float

    def __post_init__(self):
        if not (math.isfinite(self.omega) and self.omega > 0.0):
            raise ValueError(f"the rotor speed must be positive, got {self.omega!r} rad/s")

    def drive(self) -> Drive:
        omega = self.omega
        return Drive(SHAFT_AXIS, lambda t: omega * t, lambda t: omega, lambda t: 0.0)


@dataclass(frozen=True)
class Governor:
    """A PI governor on the rotor speed: shaft torque Q = Q_0 - k_p (Omega - Omega_ref) -
    k_i integral (Omega - Omega_ref) dt, Omega_ref the shaft's nominal speed and Q_0 its
    prescribed torque (k_p N m s/rad, k_i N m/rad)."""

    proportional: float
    integral: float = 0.0

    def __post_init__(self):
        if not (self.proportional > 0.0 and self.integral >= 0.0):
            raise ValueError(
                "a governor needs a positive proportional gain and a non-negative integral "
                f"gain, got {self.proportional!r} N m s/rad and {self.integral!r} N m/rad"
            )


@dataclass(frozen=True)
class FreeSpeed:
    """The hub turning freely about the shaft on a revolute joint to the ground, starting at
    ``omega`` (rad/s, also the nominal speed), with the drive train's polar ``inertia``
    (kg m^2, besides the blades') and the shaft ``torque`` (N m; 0: autorotation), or a
    :class:`Governor` on top of it (docs/theory/rotor.md, "Free rotor speed")."""

    omega: float
    inertia: float
    torque: float = 0.0
    governor: Governor | None = None

    def __post_init__(self):
        if not (math.isfinite(self.omega) and self.omega > 0.0):
            raise ValueError(f"the rotor speed must be positive, got {self.omega!r} rad/s")
        if not (math.isfinite(self.inertia) and self.inertia > 0.0):
            raise ValueError(
                f"a free rotor speed needs a positive drive-train inertia, got {self.inertia!r}"
            )
        if not math.isfinite(self.torque):
            raise ValueError(f"the shaft torque must be finite, got {self.torque!r}")


@dataclass(frozen=True)
class Placement:
    """The rotor's hub frame H in the flight frame F (x along the wind, downstream; z up;
    docs/conventions.md): H is F turned about y by the shaft tilt alpha_s (aft, i.e. nose up,
    positive), so that the free stream V (1, 0, 0) in F is V (cos alpha_s, 0, sin alpha_s)
    in H. The model lives in H (the inertial frame); the placement turns what comes from the
    flight frame (the free stream) into H."""

    shaft_tilt: float = 0.0  # rad

    def hub_from_flight(self) -> np.ndarray:
        """The rotation tensor taking flight-frame components to hub-frame components."""
        c, s = math.cos(self.shaft_tilt), math.sin(self.shaft_tilt)
        return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])

    def free_stream(self, wind_speed: float) -> np.ndarray:
        """The free stream in H of a wind ``wind_speed`` (m/s) along +x of F."""
        return self.hub_from_flight() @ np.array([float(wind_speed), 0.0, 0.0])


@dataclass(frozen=True)
class RotorDesign:
    """Everything that makes the rotor, independent of the flight condition."""

    n_blades: int
    radius: float
    hub: Hub
    blade: ElasticBlade | RigidBlade
    aero: BladeAero
    shaft: PrescribedSpeed | FreeSpeed
    placement: Placement = Placement()

    @property
    def speed(self) -> float:
        """Nominal rotor speed Omega (rad/s)."""
        return self.shaft.omega

    @property
    def blade_start(self) -> float:
        """Radius (m, along the coned span) of the blade root."""
        return self.hub.blade_start


@dataclass(frozen=True)
class FlightCondition:
    """Wind speed along +x of the flight frame (m/s), the air, and gusts on top of the wind
    (:mod:`mbrotor.aeroelastic.gusts`, in the hub frame)."""

    wind_speed: float
    air: AirData
    gusts: tuple = ()

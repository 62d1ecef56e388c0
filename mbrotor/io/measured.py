"""Measured data for correlation (docs/measured-data.md): what a file is, read into arrays,
and compared with a trimmed revolution. No measured data ships with mbrotor: point to the
workshop files you have.

:func:`read_measured` tells the kinds apart by their VARIABLES:

- azimuth columns (no VARIABLES, or a first variable named ``psi``/``azimuth``): rows of
  (azimuth deg, value, ...), a new ZONE starts a new series named by its ``T="..."``; further
  columns are ignored; the value is M^2 Cn at the case's ``m2cn_radius``;
- an airload series (one variable, e.g. ``CnM2``, ``CmM2``; ``CnM2_BL_ca.tec``): a Tecplot
  zone of N values at psi_k = k 360/N deg, k = 0..N-1, one revolution of the reference blade;
  the radius is read from the TITLE (``... at 87% radius ...``);
- vortex locations (``xhub``, ``yhub``, ``zhub``; ``dnw_adv_bl53.tec``): PIV vortex centres
  in the HART II hub frame, which is mbrotor's hub frame H (x aft, y advancing side, z up
  the shaft): taken over as they are; a zone titled "Adv." must lie at y > 0, "Ret." at
  y < 0, or the file is refused as being in another frame;
- a noise carpet (``y_mic``, ``x_traverse``, ...; ``bl-contour-meas.tec``): the SPL maps of
  the microphone traverse, read and checked (the noise command uses them; a trim refuses
  them).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mbrotor.io.tecplot import (
    TecplotError,
    TecplotFile,
    find_variables,
    normalized_name,
    read_lines,
    read_tecplot,
)
from mbrotor.rotor.correlation import (
    AirloadCorrelation,
    VortexMiss,
    airload_correlation,
    vortex_miss,
)

#: workshop airload variables -> the recorded revolution's array
AIRLOADS = {"cnm2": "m2cn", "cmm2": "m2cm"}
VORTEX_COLUMNS = ("psi", "xhub", "yhub", "zhub")
CARPET_COLUMNS = ("y_mic", "x_traverse", "z", "bvispl", "lowspl", "oaspl")


class MeasuredDataError(ValueError):
    """A measured-data file is unreadable or malformed (names file and line)."""


@dataclass(frozen=True)
class MeasuredSeries:
    """One revolution of a measured airload of the reference blade (blade 1)."""

    name: str
    psi_deg: np.ndarray
    value: np.ndarray
    quantity: str = "CnM2"
    r_bar: float | None = None  # r/R the file states; None: the case's m2cn_radius
    source: str = ""  # the file it came from


@dataclass(frozen=True)
class VortexLocations:
    """PIV vortex centres (m, hub frame H) with blade 1 at ``psi_deg``, one row each."""

    path: Path
    title: str
    zone_names: tuple[str, ...]
    zone: np.ndarray  # (n,) index into zone_names
    psi_deg: np.ndarray
    points: np.ndarray  # (n, 3)
    inboard: np.ndarray  # (n,) bool: a zone titled "inboard" (not a tip vortex)


@dataclass(frozen=True)
class NoiseCarpet:
    """SPL maps of the microphone traverse, (J, I) arrays in the file's own frame."""

    path: Path
    title: str
    y_mic: np.ndarray
    x_traverse: np.ndarray
    z: np.ndarray
    bvi_spl: np.ndarray
    low_spl: np.ndarray
    oaspl: np.ndarray


def read_measured(path) -> list[MeasuredSeries] | VortexLocations | NoiseCarpet:
    """What the file at ``path`` is, read (module text): a list of airload series, vortex
    locations or a noise carpet."""
    path = Path(path)
    try:
        lines = read_lines(path, "measured-data")
        found = find_variables(path, lines)
        if found is None or normalized_name(found[0][0]).startswith(("psi", "azimuth")):
            return _read_columns(path, lines)
        tec = read_tecplot(path, lines)
    except TecplotError as exc:
        raise MeasuredDataError(str(exc)) from None
    names = [normalized_name(v) for v in tec.variables]
    if all(any(n.startswith(c) for n in names) for c in ("xhub", "yhub", "zhub")):
        return _vortices(tec, names)
    if "y_mic" in names and "x_traverse" in names:
        return _carpet(tec, names)
    if len(names) == 1:
        return _series(tec)
    raise MeasuredDataError(
        f"{path}, line {tec.variables_line}: unknown variables {list(tec.variables)}; expected "
        'one airload ("CnM2", "CmM2"), the PIV vortex columns (datapoint, PIV location, '
        "PSI[deg.], xhub[m], yhub[m], zhub[m]), the noise-carpet columns (y_mic, x_traverse, "
        "z, BVISPL..., LOWSPL..., OASPL...) or azimuth columns (psi, value)"
    )


def _read_columns(path: Path, lines: list[str]) -> list[MeasuredSeries]:
    """Azimuth columns: (azimuth deg, value) rows, one series per ZONE (module text)."""
    series, name, rows = [], path.stem, []

    def close():
        if rows:
            data = np.array(rows)
            series.append(MeasuredSeries(name, data[:, 0], data[:, 1], source=str(path)))

    for number, raw in enumerate(lines, start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        head = line.split("=", 1)[0].strip().upper()
        if head in ("TITLE", "VARIABLES") or (not rows and line.startswith('"')):
            continue
        if line.upper().startswith("ZONE"):
            close()
            rows = []
            found = re.search(r'T\s*=\s*"([^"]*)"', line, flags=re.IGNORECASE)
            name = found.group(1) if found else f"{path.stem} zone {len(series) + 1}"
            continue
        fields = [f for f in re.split(r"[\s,]+", line) if f]
        try:
            values = [float(f) for f in fields[:2]]
        except ValueError:
            raise MeasuredDataError(
                f"{path}, line {number}: expected numbers (azimuth deg, value), got {raw.strip()!r}"
            ) from None
        if len(values) < 2 or not np.all(np.isfinite(values)):
            raise MeasuredDataError(
                f"{path}, line {number}: expected two finite numbers (azimuth deg, value), "
                f"got {raw.strip()!r}"
            )
        rows.append(values)
    close()
    if not series:
        raise MeasuredDataError(f"{path}: no data rows (azimuth deg, value) found")
    return series


def _radius(title: str) -> float | None:
    """r/R from a title such as "CnM2 at 87% radius" or "r/R = 0.87"."""
    found = re.search(r"([0-9]+(?:\.[0-9]*)?)\s*%\s*radius", title, flags=re.IGNORECASE)
    if found:
        return float(found.group(1)) / 100.0
    found = re.search(r"r\s*/\s*R\s*=\s*([0-9]*\.?[0-9]+)", title, flags=re.IGNORECASE)
    return float(found.group(1)) if found else None


def _series(tec: TecplotFile) -> list[MeasuredSeries]:
    """An airload series: N values at psi_k = k 360/N per zone (module text)."""
    quantity = tec.variables[0]
    out = []
    for zone in tec.zones:
        if zone.shape[1:] != (1, 1):
            raise MeasuredDataError(
                f"{tec.path}, line {zone.line}: an airload series is one revolution, "
                f"I values with J = K = 1; the zone has I, J, K = {zone.shape}"
            )
        values = zone.data[:, 0]
        name = (
            tec.path.stem if len(tec.zones) == 1 else zone.title or f"{tec.path.stem} {zone.line}"
        )
        psi = np.arange(values.size) * (360.0 / values.size)
        radius = _radius(zone.title) or _radius(tec.title)
        out.append(MeasuredSeries(name, psi, values, quantity, radius, str(tec.path)))
    return out


def _column(tec: TecplotFile, names: list[str], prefix: str) -> int:
    return next(i for i, n in enumerate(names) if n.startswith(prefix))


def _vortices(tec: TecplotFile, names: list[str]) -> VortexLocations:
    """PIV vortex centres (module text); the zone sides checked against H's y axis."""
    if not any(n.startswith("psi") for n in names):
        raise MeasuredDataError(
            f"{tec.path}, line {tec.variables_line}: vortex locations need a PSI[deg.] column "
            f"besides xhub, yhub, zhub; got {list(tec.variables)}"
        )
    psi_col = _column(tec, names, "psi")
    xyz = [_column(tec, names, c) for c in ("xhub", "yhub", "zhub")]
    zone, psi, points, inboard = [], [], [], []
    for index, z in enumerate(tec.zones):
        title = z.title.lower()
        y = z.data[:, xyz[1]]
        for side, word, sign in (("advancing", "adv", 1.0), ("retreating", "ret", -1.0)):
            if re.search(rf"\b{word}", title) and np.any(sign * y <= 0.0):
                raise MeasuredDataError(
                    f"{tec.path}, line {z.line}: zone {z.title!r} is on the {side} side but has "
                    f"yhub {'<=' if sign > 0 else '>='} 0; mbrotor takes the HART II hub frame "
                    "(y toward the advancing side) as its own (docs/measured-data.md)"
                )
        zone += [index] * len(y)
        psi.append(z.data[:, psi_col])
        points.append(z.data[:, xyz])
        inboard += ["inboard" in title] * len(y)
    return VortexLocations(
        tec.path,
        tec.title,
        tuple(z.title for z in tec.zones),
        np.array(zone, int),
        np.concatenate(psi),
        np.concatenate(points),
        np.array(inboard, bool),
    )


def _carpet(tec: TecplotFile, names: list[str]) -> NoiseCarpet:
    """The noise carpet: one I x J zone of the six columns (module text)."""
    missing = [c for c in CARPET_COLUMNS if not any(n.startswith(c) for n in names)]
    if missing or len(tec.zones) != 1 or tec.zones[0].shape[2] != 1:
        raise MeasuredDataError(
            f"{tec.path}, line {tec.variables_line}: a noise carpet is one I x J zone of "
            f"y_mic, x_traverse, z, BVISPL, LOWSPL, OASPL; got variables {list(tec.variables)} "
            f"in {len(tec.zones)} zone(s)"
        )
    zone = tec.zones[0]
    i, j, _ = zone.shape
    grid = [zone.data[:, _column(tec, names, c)].reshape(j, i) for c in CARPET_COLUMNS]
    return NoiseCarpet(tec.path, tec.title, *grid)


@dataclass(frozen=True)
class AirloadComparison:
    """A measured series against the computed one at the same radius."""

    series: MeasuredSeries
    quantity: str  # the recorded array: "m2cn" or "m2cm"
    r_bar: float
    radius_source: str  # "file" or "case"
    psi_computed: np.ndarray
    computed: np.ndarray
    metrics: AirloadCorrelation


@dataclass(frozen=True)
class VortexComparison:
    """Measured vortex centres against the computed tip vortices (inboard zones: NaN)."""

    locations: VortexLocations
    miss: VortexMiss
    dzeta_deg: float


def check_for_trim(path, data, wake: bool) -> str | None:
    """Why ``mbrotor trim`` cannot use this measured file, or None; ``wake``: the case's
    inflow model records a wake (free-vortex or state-space)."""
    if isinstance(data, NoiseCarpet):
        return (
            f"{path}: a noise carpet (y_mic, x_traverse, SPL maps) is for the noise command; "
            "--measured takes airload series and vortex locations"
        )
    if isinstance(data, VortexLocations) and not wake:
        return (
            f"{path}: vortex locations compare with a computed wake; the case's inflow model "
            "records none (use model = 'free-wake' or 'state-space-wake')"
        )
    for series in data if isinstance(data, list) else ():
        if normalized_name(series.quantity) not in AIRLOADS:
            return (
                f"{path}: {series.quantity!r} has no computed counterpart "
                f"(expected one of {sorted(AIRLOADS)})"
            )
    return None


def compare(measured, outcome, rotor, m2cn_radius: float) -> list:
    """Each measured item (a :func:`read_measured` result) against the recorded revolution
    of a trim ``outcome``: :class:`AirloadComparison` per series, :class:`VortexComparison`
    per vortex file."""
    from mbrotor.rotor.record import azimuth, m2cn_at

    a = outcome.record.arrays()
    psi = np.degrees(azimuth(rotor, a["time"], a["hub_azimuth"]))
    order = np.argsort(psi)
    out = []
    for data in measured:
        if isinstance(data, VortexLocations):
            settings = rotor.inflow.settings
            shots = np.degrees(azimuth(rotor, a["wake_time"]))
            miss = vortex_miss(data.psi_deg, data.points, shots, a["wake"], rotor.design.n_blades)
            miss.distance[data.inboard] = np.nan
            out.append(VortexComparison(data, miss, float(np.degrees(settings.dzeta))))
            continue
        for series in data:
            key = AIRLOADS[normalized_name(series.quantity)]
            r_bar = m2cn_radius if series.r_bar is None else series.r_bar
            computed = m2cn_at(rotor, a[key][order, 0], r_bar)
            metrics = airload_correlation(series.psi_deg, series.value, psi[order], computed)
            source = "case" if series.r_bar is None else "file"
            out.append(AirloadComparison(series, key, r_bar, source, psi[order], computed, metrics))
    return out


def comparison_labels(comparisons) -> list[str]:
    """A unique name per comparison (series or vortex file name; letters, digits, ``_.-``):
    its HDF5 group and figure suffix."""
    labels = []
    for item in comparisons:
        name = item.series.name if isinstance(item, AirloadComparison) else item.locations.path.stem
        base = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_.") or "measured"
        label, n = base, 1
        while label in labels:
            n += 1
            label = f"{base}_{n}"
        labels.append(label)
    return labels

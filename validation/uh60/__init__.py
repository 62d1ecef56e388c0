"""UH-60-like articulated rotor (issue 15): the flight-mechanics cases of
:mod:`validation.uh60.cases` on the rotor of ``hover.toml`` (README.md in this folder)."""

from validation.uh60 import cases as _cases  # noqa: F401  (registers uh60-*)
from validation.uh60 import linear as _linear  # noqa: F401  (registers uh60-linear)

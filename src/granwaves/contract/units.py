"""One unit expression per quantity, and how a file writes it.

Code units: rho = 1 (the grain density, a mass per area: the cell is 2D), d = 1 (the mean
grain diameter), and the engine's unit of time. In an expression, `gamma_dot` stands for the
inverse of that time unit (the nominal shear rate is `shear_rate` of them), so that a 2D
stress (a force per length: P, tau, kn) is rho d^2 gamma_dot^2, a force per grain
rho d^3 gamma_dot^2 and a force density (a force per area) rho d gamma_dot^2. Paper units
divide by the run's own P: a frequency in sqrt(P/rho)/d, a response in d/sqrt(rho P), a force
density in P/d.

UDUNITS cannot name rho, d or the code's time, so a file writes (cf_attrs): `units` = the
expression where UDUNITS parses it ("1" for a pure number, "rad" for an angle), else "1" (the
value is a pure number in the code's or the paper's system of units) with the expression in
`unit_scale` (the project's convention; docs/run-file.md).
"""

from __future__ import annotations

DIMENSIONLESS = "1"
ANGLE = "rad"
LENGTH = "d"
TIME = "1/gamma_dot"
RATE = "gamma_dot"
ANGULAR_FREQUENCY = "rad gamma_dot"
VELOCITY = "d gamma_dot"
VELOCITY_SQUARED = "d^2 gamma_dot^2"
#: A one-sided PSD of a velocity per unit angular frequency.
VELOCITY_PSD = "d^2 gamma_dot / rad"
#: A one-sided PSD of a pure number (a density contrast) per unit angular frequency.
DIMENSIONLESS_PSD = "1/(rad gamma_dot)"
STRESS = "rho d^2 gamma_dot^2"
FORCE = "rho d^3 gamma_dot^2"
FORCE_DENSITY = "rho d gamma_dot^2"
ENERGY = "rho d^4 gamma_dot^2"
NUMBER_DENSITY = "1/d^2"
WAVENUMBER = "1/d"
#: A velocity per force density (the forced response chi).
SUSCEPTIBILITY = "1/(rho gamma_dot)"
PAPER_FREQUENCY = "sqrt(P/rho)/d"
PAPER_VELOCITY = "sqrt(P/rho)"
PAPER_SUSCEPTIBILITY = "d/sqrt(rho P)"
PAPER_FORCE_DENSITY = "P/d"
#: Global attributes that hold text; and a run parameter that is a file path.
TEXT = ""
PATH = "path"

#: Expressions UDUNITS parses as they are.
UDUNITS = (DIMENSIONLESS, ANGLE)
#: Every expression a file may carry.
VOCABULARY = (DIMENSIONLESS, ANGLE, LENGTH, TIME, RATE, ANGULAR_FREQUENCY, VELOCITY,
              VELOCITY_SQUARED, VELOCITY_PSD, DIMENSIONLESS_PSD, STRESS, FORCE, FORCE_DENSITY,
              ENERGY, NUMBER_DENSITY, WAVENUMBER, SUSCEPTIBILITY, PAPER_FREQUENCY, PAPER_VELOCITY,
              PAPER_SUSCEPTIBILITY, PAPER_FORCE_DENSITY, TEXT, PATH)
#: The attribute that holds an expression UDUNITS cannot parse.
SCALE_ATTR = "unit_scale"


def cf_attrs(expression: str) -> dict[str, str]:
    """The unit attributes of a variable of unit `expression`: {units} or {units,
    unit_scale} (module docstring)."""
    if expression in UDUNITS:
        return {"units": expression}
    return {"units": DIMENSIONLESS, SCALE_ATTR: expression}

"""Material and cross-section of the beam elements (seed Table 4).

References
----------
.. [1] Seed paper (AMOS 2019), Appendix 7.1, Table 4 "Parameters of structural model":
   aluminium, E = 70.0 GPa, G = 28.0 GPa, rho = 2857.4 kg/m^3, strip width 0.02 m,
   thickness 0.002 m.
.. [2] W. C. Young, R. G. Budynas, *Roark's Formulas for Stress and Strain*, 7th ed.,
   McGraw-Hill, 2002, Table 10.7 case 4 (solid rectangular section, torsion constant).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from spinevo.errors import check

__all__ = ["Material", "Section", "SEED_MATERIAL", "SEED_SECTION"]


def _positive_finite(name: str, value: float) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    check(ok and value > 0, name, value, "a finite number > 0")


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    G : float
        Shear modulus [Pa].
    rho : float
        Density [kg/m^3].

    Raises
    ------
    spinevo.errors.ParameterError
        If a value is not finite and strictly positive.
    """

    E: float
    G: float
    rho: float

    def __post_init__(self) -> None:
        for name in ("E", "G", "rho"):
            value = getattr(self, name)
            if hasattr(value, "item") and not isinstance(value, (int, float)):
                value = value.item()  # accept numpy scalars
                object.__setattr__(self, name, value)
            _positive_finite(f"Material.{name}", value)
            object.__setattr__(self, name, float(value))


@dataclass(frozen=True)
class Section:
    """Solid rectangular strip cross-section.

    The width lies along the element's local y axis and the thickness along its local
    z axis, so the strip's normal is local z (the element's "up" vector, see
    :class:`spinevo.structure.Frame`). Bending about local y (displacement along z,
    "flap") uses the weak ``Iy``; bending about local z (in-plane) the strong ``Iz``.

    Parameters
    ----------
    width : float
        Strip width b along local y [m].
    thickness : float
        Strip thickness t along local z [m].

    Notes
    -----
    A = b t, Iy = b t^3 / 12, Iz = t b^3 / 12, Ip = Iy + Iz (polar second moment, used
    for the torsional rotary mass rho Ip L / 3 of the element), and the St-Venant torsion
    constant of a solid rectangle with b >= t (Roark [2]_, Table 10.7 case 4, written
    with the full sides)::

        J = b t^3 [1/3 - 0.21 (t/b) (1 - (t/b)^4 / 12)]

    which tends to the thin-strip limit b t^3 / 3 as t/b -> 0 (for the seed strip,
    t/b = 0.1, J is 6.3 % below that limit). The formula is symmetric in use: the
    larger side is taken as b whichever of width/thickness it is.

    References
    ----------
    .. [1] Seed paper, Table 4.
    .. [2] Young & Budynas, Roark's Formulas for Stress and Strain, 7th ed., Table 10.7.
    """

    width: float
    thickness: float

    def __post_init__(self) -> None:
        for name in ("width", "thickness"):
            value = getattr(self, name)
            if hasattr(value, "item") and not isinstance(value, (int, float)):
                value = value.item()
            _positive_finite(f"Section.{name}", value)
            object.__setattr__(self, name, float(value))

    @property
    def area(self) -> float:
        """Cross-sectional area A = b t [m^2]."""
        return self.width * self.thickness

    @property
    def Iy(self) -> float:
        """Second moment about local y, b t^3 / 12 [m^4] (weak axis, flap bending)."""
        return self.width * self.thickness**3 / 12.0

    @property
    def Iz(self) -> float:
        """Second moment about local z, t b^3 / 12 [m^4] (strong axis, in-plane bending)."""
        return self.thickness * self.width**3 / 12.0

    @property
    def Ip(self) -> float:
        """Polar second moment Iy + Iz [m^4] (rotary mass of torsion)."""
        return self.Iy + self.Iz

    @property
    def J(self) -> float:
        """St-Venant torsion constant of the solid rectangle (Roark) [m^4]."""
        b = max(self.width, self.thickness)
        t = min(self.width, self.thickness)
        r = t / b
        return b * t**3 * (1.0 / 3.0 - 0.21 * r * (1.0 - r**4 / 12.0))


SEED_MATERIAL = Material(E=70.0e9, G=28.0e9, rho=2857.4)
"""Aluminium of the seed paper, Table 4."""

SEED_SECTION = Section(width=0.02, thickness=0.002)
"""Aluminium strip of the seed paper, Table 4 (20 mm x 2 mm)."""

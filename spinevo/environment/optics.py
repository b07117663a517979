"""Surface optical properties for solar radiation pressure and photometry.

A surface reflects a fraction ``rho_s`` of the incident solar flux specularly and ``rho_d``
diffusely (Lambertian) and absorbs ``alpha = 1 - rho_s - rho_d``; the absorbed flux is re-emitted
at once as Lambertian thermal radiation, split between the facet's front and back in proportion
to their emissivities.

Default materials (ASSUMPTIONS, not measurements of GOES-8; the absorptance and emissivity values
lie in the ranges tabulated for these surfaces in Gilmore (ed.) 2002, *Spacecraft Thermal Control
Handbook* vol. I, App. A; the split of the reflected part into specular and diffuse is our
judgement, stated in the last column):

===============  =====  =====  =====  ===========  ================================================
material         rho_s  rho_d  alpha  emissivity   reasoning
===============  =====  =====  =====  ===========  ================================================
``solar_cell``   0.05   0.05   0.90   0.85         cells built to absorb; the glossy coverglass
                                                   gives the small specular part
``panel_back``   0.00   0.10   0.90   0.85         graphite/Kapton array substrate, dark and matt
``mli``          0.30   0.15   0.55   0.70         aluminised-Kapton outer blanket: shiny but
                                                   crinkled, so partly diffuse
``white_sail``   0.10   0.70   0.20   0.85         white, matt coated film
``black_sail``   0.00   0.05   0.95   0.85         black film
``cfrp``         0.00   0.10   0.90   0.80         bare carbon-fibre boom
``absorber``     0.00   0.00   1.00   1.00         ideal black body (validation)
===============  =====  =====  =====  ===========  ================================================

The override path (:func:`materials`) takes a mapping shaped like a ``[satellite.optics]`` TOML
table: ``{material: {"rho_s": .., "rho_d": .., "emissivity": ..}}``; every value is checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from spinevo.errors import ParameterError, check

__all__ = ["Optical", "DEFAULT_MATERIALS", "materials"]


@dataclass(frozen=True)
class Optical:
    """Optical properties of one surface.

    Parameters
    ----------
    rho_s : float
        Specular reflectance, in [0, 1].
    rho_d : float
        Diffuse (Lambertian) reflectance, in [0, 1], with rho_s + rho_d <= 1.
    emissivity : float
        Hemispherical infrared emissivity, in [0, 1].
    """

    rho_s: float
    rho_d: float
    emissivity: float

    def __post_init__(self) -> None:
        self._validate("optics")

    def _validate(self, where: str) -> None:
        for name in ("rho_s", "rho_d", "emissivity"):
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            check(ok and 0.0 <= v <= 1.0, f"{where}.{name}", v, "a number in [0, 1]")
        check(self.rho_s + self.rho_d <= 1.0 + 1e-15, f"{where}.rho_s + {where}.rho_d",
              self.rho_s + self.rho_d, "at most 1 (the absorbed part alpha = 1 - rho_s - rho_d is >= 0)")

    @property
    def alpha(self) -> float:
        """Solar absorptance 1 - rho_s - rho_d."""
        return max(0.0, 1.0 - self.rho_s - self.rho_d)


DEFAULT_MATERIALS: dict[str, Optical] = {
    "solar_cell": Optical(0.05, 0.05, 0.85),
    "panel_back": Optical(0.00, 0.10, 0.85),
    "mli": Optical(0.30, 0.15, 0.70),
    "white_sail": Optical(0.10, 0.70, 0.85),
    "black_sail": Optical(0.00, 0.05, 0.85),
    "cfrp": Optical(0.00, 0.10, 0.80),
    "absorber": Optical(0.00, 0.00, 1.00),
}

_KEYS = ("rho_s", "rho_d", "emissivity")


def materials(overrides: dict | None = None, *, where: str = "satellite.optics") -> dict[str, Optical]:
    """The default materials with ``overrides`` applied, every value validated.

    Parameters
    ----------
    overrides : dict, optional
        ``{material: {"rho_s": float, "rho_d": float, "emissivity": float}}``; a material may
        give only some keys (the rest keep their default). Unknown materials or keys, values
        outside [0, 1] and rho_s + rho_d > 1 raise :class:`spinevo.errors.ParameterError`
        naming ``where.material.key``.
    where : str
        Prefix of the names in error messages (the scenario table).

    Returns
    -------
    dict of str to Optical
    """
    out = dict(DEFAULT_MATERIALS)
    if overrides is None:
        return out
    check(isinstance(overrides, dict), where, overrides, "a table {material: {rho_s, rho_d, emissivity}}")
    for mat, table in overrides.items():
        if mat not in DEFAULT_MATERIALS:
            raise ParameterError(f"{where}.{mat} is an unknown material; expected one of "
                                 f"{sorted(DEFAULT_MATERIALS)}")
        check(isinstance(table, dict), f"{where}.{mat}", table, "a table with keys rho_s, rho_d, emissivity")
        bad = sorted(set(table) - set(_KEYS))
        if bad:
            raise ParameterError(f"{where}.{mat}: unknown key(s) {bad}; expected some of {list(_KEYS)}")
        base = DEFAULT_MATERIALS[mat]
        vals = {k: table.get(k, getattr(base, k)) for k in _KEYS}
        for k, v in vals.items():
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            check(ok and 0.0 <= v <= 1.0, f"{where}.{mat}.{k}", v, "a number in [0, 1]")
        check(vals["rho_s"] + vals["rho_d"] <= 1.0 + 1e-15, f"{where}.{mat}.rho_s + rho_d",
              vals["rho_s"] + vals["rho_d"], "at most 1 (alpha = 1 - rho_s - rho_d must be >= 0)")
        out[mat] = Optical(float(vals["rho_s"]), float(vals["rho_d"]), float(vals["emissivity"]))
    return out

"""A GOES-like satellite (GOES I–M / GOES-8 configuration) for the flexible model.

Configuration (GOES I–M, NOAA/NASA; launch mass 2105 kg): a box bus of about 2 m, one
solar-array wing on one side and, on the opposite side, a solar sail on a long boom that
balances the solar-pressure torque of the array. The exact dimensions, masses and inertias
of GOES-8 are not published in anything this project has, so every number below is an
ASSUMPTION with its reasoning, and every one can be overridden by keyword.

Assumptions (structure axes S: x along the bus width, y along the array/boom line, z the
array normal at the reference rotation; origin at the bus centre):

=====================  ========  ==============================================================
parameter              default   reasoning
=====================  ========  ==============================================================
bus_mass               930 kg    2105 kg at launch minus ~1100 kg of apogee/station-keeping
                                 propellant, less the appendages; a retired (graveyard,
                                 propellant depleted) GOES-8 is ~1000 kg dry.
bus_size               2.0 x     "a box bus of about 2 m" (issue 3); uniform box inertia.
                       2.0 x
                       2.3 m
wing_length            4.8 m     two ~2.4 m panels, typical of a ~1 kW array (GOES I–M ~1 kW
                                 EOL); plus a yoke.
wing_width             2.2 m
yoke_length            1.0 m     keeps the panels clear of the bus.
wing_mass              60 kg     ~2 kg/m^2 panels (honeycomb + cells) over ~10.6 m^2, plus yoke.
wing_elements          6         elements along each rail (convergence: see the tests).
boom_length            10.0 m    "long boom": the sail must balance the array's pressure arm.
boom_mass              5 kg      thin-walled CFRP tube, ~0.5 kg/m.
sail_mass              10 kg     ~5 m^2 of film on a frame, lumped at the tip.
boom_E_I               3.9e4     EI of a 50 mm radius, 1 mm wall CFRP tube (E = 100 GPa):
                       N m^2     pi R^3 t E; represented by an equivalent solid square section.
joint_k                2000      hinge (array drive / boom deployment hinge) stiffness about
                       N m/rad   both axes; puts the wing hinge mode near 0.3 Hz, in the range
                                 reported for large arrays (0.1–1 Hz).
=====================  ========  ==============================================================

The joint law (linear stiffness, optional viscous part and Bouc–Wen) is a parameter too.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from spinevo.errors import ParameterError, check
from spinevo.structure.frame import Frame
from spinevo.structure.material import Material, Section
from spinevo.structure.satellite import Appendage, Bus, JointLaw, SatelliteStructure

__all__ = ["GoesParameters", "goes_like_satellite"]

_AL = Material(E=70.0e9, G=26.0e9, rho=2700.0)


@dataclass(frozen=True)
class GoesParameters:
    """Overridable assumptions of :func:`goes_like_satellite` (SI units; see module table)."""

    bus_mass: float = 930.0
    bus_size: tuple = (2.0, 2.0, 2.3)
    wing_length: float = 4.8
    wing_width: float = 2.2
    yoke_length: float = 1.0
    wing_mass: float = 60.0
    wing_elements: int = 6
    wing_rail_width: float = 0.06
    wing_rail_thickness: float = 0.012
    boom_length: float = 10.0
    boom_mass: float = 5.0
    sail_mass: float = 10.0
    sail_width: float = 2.0
    boom_E_I: float = 3.9e4
    boom_elements: int = 6
    joint_k: float = 2000.0
    joint: JointLaw | None = None
    n_modes: int = 6

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float) or isinstance(v, int):
                check(math.isfinite(v) and v > 0, f"goes.{f.name}", v, "a finite number > 0")
        check(len(self.bus_size) == 3 and all(s > 0 for s in self.bus_size), "goes.bus_size",
              self.bus_size, "three sizes > 0 m")


def _wing(p: GoesParameters, y0: float) -> tuple[Frame, int, tuple]:
    """Ladder wing: yoke (two rails converging to the root) + panels, in the x-y plane."""
    n = p.wing_elements
    hw = 0.5 * p.wing_width
    ys = y0 + p.yoke_length + np.linspace(0.0, p.wing_length, n + 1)
    nodes = [(0.0, y0, 0.0)]
    for y in ys:
        nodes += [(-hw, y, 0.0), (hw, y, 0.0)]
    nodes = np.array(nodes)
    el = [(0, 1), (0, 2)]                                    # yoke
    for i in range(n + 1):
        a, b = 1 + 2 * i, 2 + 2 * i
        el.append((a, b))                                    # cross member
        if i < n:
            el += [(a, a + 2), (b, b + 2)]                   # rails
    el = np.array(el)
    sec = Section(width=p.wing_rail_width, thickness=p.wing_rail_thickness)
    frame0 = Frame(nodes, el, _AL, sec)
    extra = p.wing_mass - frame0.mass()
    check(extra >= 0, "goes.wing_mass", p.wing_mass,
          f"at least the rail mass {frame0.mass():.3g} kg (lower wing_rail_* or raise wing_mass)")
    masses = np.zeros(len(nodes))
    masses[1:] = extra / (len(nodes) - 1)                    # panel substrate + cells, spread
    return Frame(nodes, el, _AL, sec, node_masses=masses), 0, ("x", "z")


def _boom(p: GoesParameters, y0: float) -> tuple[Frame, int, tuple]:
    """Boom along -y with the sail lumped on a short cross bar at its tip."""
    n = p.boom_elements
    ys = y0 - np.linspace(0.0, p.boom_length, n + 1)
    hs = 0.5 * p.sail_width
    nodes = np.vstack([np.column_stack([np.zeros(n + 1), ys, np.zeros(n + 1)]),
                       [(-hs, ys[-1], 0.0), (hs, ys[-1], 0.0)]])
    el = np.array([(i, i + 1) for i in range(n)] + [(n, n + 1), (n, n + 2)])
    # equivalent solid square section of the tube: same mass per length, same EI
    b = 0.02
    A = b * b
    I_sq = b**4 / 12.0
    total_len = p.boom_length + p.sail_width
    rho = p.boom_mass / (A * total_len)
    E = p.boom_E_I / I_sq
    mat = Material(E=E, G=E / 2.6, rho=rho)
    masses = np.zeros(len(nodes))
    masses[n:] = p.sail_mass / 3.0
    return Frame(nodes, el, mat, Section(width=b, thickness=b), node_masses=masses), 0, ("x", "z")


def goes_like_satellite(**overrides) -> SatelliteStructure:
    """GOES-like satellite: rigid box bus, one flexible solar-array wing, boom + solar sail.

    Parameters
    ----------
    **overrides
        Any field of :class:`GoesParameters` (unknown names raise ParameterError).

    Returns
    -------
    SatelliteStructure
    """
    known = {f.name for f in dataclasses.fields(GoesParameters)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ParameterError(f"goes_like_satellite: unknown parameter(s) {unknown}; "
                             f"expected some of {sorted(known)}")
    p = GoesParameters(**overrides)
    sx, sy, sz = p.bus_size
    J = p.bus_mass / 12.0 * np.diag([sy**2 + sz**2, sx**2 + sz**2, sx**2 + sy**2])
    bus = Bus(mass=p.bus_mass, inertia=J, center=np.zeros(3), half_extents=0.5 * np.array(p.bus_size))
    joint = JointLaw(k=p.joint_k) if p.joint is None else p.joint
    wing, rw, axw = _wing(p, 0.5 * sy)
    boom, rb, axb = _boom(p, -0.5 * sy)
    apps = (Appendage(wing, rw, joint, axw, n_modes=p.n_modes, name="solar_array"),
            Appendage(boom, rb, joint, axb, n_modes=p.n_modes, name="solar_sail"))
    return SatelliteStructure(bus=bus, appendages=apps, name="goes-like")

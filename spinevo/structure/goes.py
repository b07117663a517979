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
array_angle            0 rad     the wing (yoke and panels) turned about the array/boom line
                                 (+y, right-handed) from the reference (flat in the x-y plane,
                                 cells facing +z): GOES-8's end-of-life array angle (cant) is not
                                 known; 0 is the reference, not a finding.
boom_offset            (0, 0) m  (x, z) of the boom root on the bus's -y face: the boom and
                                 sail on the y line through the bus centre by default.
bus_aspect             none      z/x edge ratio of the bus face that carries wing and boom
                                 (when given; none: ``bus_size`` as it is, 2.3/2.0 = 1.15).
=====================  ========  ==============================================================

Why the last three matter: with the defaults every appendage lies on the y line through the
centre of mass and the wing is flat, so the two largest principal moments differ by 1.5 %
only (I_int/I_max = 0.985): the separatrix and the time spent near it follow from that small
gap. The array angle moves the wing's x^2 mass moment into z^2 (the gap changes by
~m_wing w^2 (1 - cos 2 alpha) / 12), the bus aspect moves the bus's, and the boom offset tilts
the principal axes off the structure axes.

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

__all__ = ["GoesParameters", "goes_like_satellite", "wing_rotation"]

_AL = Material(E=70.0e9, G=26.0e9, rho=2700.0)


@dataclass(frozen=True)
class GoesParameters:
    """Overridable assumptions of :func:`goes_like_satellite` (SI units; see module table).

    Attributes beyond the sizes and masses
    --------------------------------------
    array_angle : float
        Rotation of the whole wing (yoke and panels, with its hinge axes) about the structure
        +y axis through the bus centre, right-handed, from the reference (wing in the x-y plane,
        cells facing +z) [rad], in [-pi, pi].
    boom_offset : tuple of 2 floats
        (x, z) of the boom root on the bus's -y face, from the y line [m]; inside the face
        (|x| <= x edge / 2, |z| <= z edge / 2). The boom stays parallel to -y.
    bus_aspect : float or None
        z/x edge ratio of the bus's +-y faces (the faces carrying wing and boom). Given: the
        x and z edges become sqrt(A / bus_aspect) and sqrt(A bus_aspect) with A = x edge *
        z edge of ``bus_size`` (same face area, same y edge, same bus mass). None: ``bus_size``
        as it is (see :attr:`bus_edges`).
    """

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
    array_angle: float = 0.0
    boom_offset: tuple = (0.0, 0.0)
    bus_aspect: float | None = None

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name in _SIGNED or v is None:
                continue
            if isinstance(v, float) or isinstance(v, int):
                check(not isinstance(v, bool) and math.isfinite(v) and v > 0, f"goes.{f.name}", v,
                      "a finite number > 0")
        check(_is_numbers(self.bus_size, 3) and all(s > 0 for s in self.bus_size), "goes.bus_size",
              self.bus_size, "three sizes > 0 m")
        check(_is_numbers((self.array_angle,), 1) and abs(self.array_angle) <= math.pi,
              "goes.array_angle", self.array_angle, "a finite angle in [-pi, pi] rad ([-180, 180] deg)")
        check(_is_numbers(self.boom_offset, 2), "goes.boom_offset", self.boom_offset,
              "two finite numbers (x, z) [m]")
        object.__setattr__(self, "boom_offset", tuple(float(v) for v in self.boom_offset))
        sx, _, sz = self.bus_edges
        bx, bz = self.boom_offset
        check(abs(bx) <= 0.5 * sx and abs(bz) <= 0.5 * sz, "goes.boom_offset", self.boom_offset,
              f"a boom root on the bus's -y face: |x| <= {0.5 * sx:.6g} m and |z| <= {0.5 * sz:.6g} m")

    @property
    def bus_edges(self) -> tuple:
        """Bus box edges (x, y, z) [m]: ``bus_size``, reshaped by ``bus_aspect`` when given."""
        sx, sy, sz = (float(v) for v in self.bus_size)
        if self.bus_aspect is None:
            return (sx, sy, sz)
        area = sx * sz
        return (math.sqrt(area / self.bus_aspect), sy, math.sqrt(area * self.bus_aspect))


#: fields that may be zero or negative (checked on their own)
_SIGNED = ("array_angle", "boom_offset", "bus_size")


def _is_numbers(values, n: int) -> bool:
    try:
        vals = tuple(values)
    except TypeError:
        return False
    return len(vals) == n and all(isinstance(v, (int, float, np.integer, np.floating))
                                  and not isinstance(v, bool) and math.isfinite(v) for v in vals)


def _wing(p: GoesParameters, y0: float) -> tuple[Frame, int, tuple]:
    """Ladder wing: yoke (two rails converging to the root) + panels, in the x-y plane, then
    turned by ``array_angle`` about +y (nodes, section orientations and hinge axes together)."""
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
    wing = Frame(nodes, el, _AL, sec, node_masses=masses)
    if p.array_angle == 0.0:
        return wing, 0, ("x", "z")
    R = wing_rotation(p.array_angle)
    # the array drive turns the yoke with the panels: the hinge axes turn too
    return wing.rotated(R), 0, (tuple(R[:, 0]), tuple(R[:, 2]))


def wing_rotation(array_angle: float) -> np.ndarray:
    """Rotation matrix (3, 3) of the wing about the structure +y axis by ``array_angle`` [rad]
    (right-handed: the reference cell normal +z turns to (sin a, 0, cos a))."""
    from scipy.spatial.transform import Rotation  # imported here: scipy.spatial costs ~0.4 s

    return Rotation.from_rotvec([0.0, float(array_angle), 0.0]).as_matrix()


def _boom(p: GoesParameters, y0: float) -> tuple[Frame, int, tuple]:
    """Boom along -y from (boom_offset x, y0, boom_offset z), the sail lumped on a short cross
    bar (along x) at its tip."""
    n = p.boom_elements
    ys = y0 - np.linspace(0.0, p.boom_length, n + 1)
    hs = 0.5 * p.sail_width
    bx, bz = p.boom_offset
    nodes = np.vstack([np.column_stack([np.zeros(n + 1), ys, np.zeros(n + 1)]),
                       [(-hs, ys[-1], 0.0), (hs, ys[-1], 0.0)]])
    if bx != 0.0 or bz != 0.0:
        nodes = nodes + np.array([bx, 0.0, bz])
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
        Structure axes S: the bus centre at the origin, the wing root at (0, y/2, 0), the boom
        root at (boom_offset x, -y/2, boom_offset z), y = the bus's y edge.
    """
    known = {f.name for f in dataclasses.fields(GoesParameters)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ParameterError(f"goes_like_satellite: unknown parameter(s) {unknown}; "
                             f"expected some of {sorted(known)}")
    p = GoesParameters(**overrides)
    sx, sy, sz = p.bus_edges
    J = p.bus_mass / 12.0 * np.diag([sy**2 + sz**2, sx**2 + sz**2, sx**2 + sy**2])
    bus = Bus(mass=p.bus_mass, inertia=J, center=np.zeros(3), half_extents=0.5 * np.array([sx, sy, sz]))
    joint = JointLaw(k=p.joint_k) if p.joint is None else p.joint
    wing, rw, axw = _wing(p, 0.5 * sy)
    boom, rb, axb = _boom(p, -0.5 * sy)
    apps = (Appendage(wing, rw, joint, axw, n_modes=p.n_modes, name="solar_array"),
            Appendage(boom, rb, joint, axb, n_modes=p.n_modes, name="solar_sail"))
    return SatelliteStructure(bus=bus, appendages=apps, name="goes-like")

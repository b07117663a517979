"""Flat facets of a satellite's outer surface, shared by the solar torque and the photometry.

A :class:`FacetModel` holds, per facet, its area, outward unit normal and centroid in the principal
body frame B (origin at the system centre of mass, the frame the integrators use), its optical
properties and whether its back is a surface of its own (``two_sided``).

Built from a :class:`spinevo.structure.satellite.SatelliteStructure` by
:func:`facets_from_structure`: the bus box's six faces from ``Bus.half_extents`` and, per
appendage, a :class:`PanelShape` (a flat rectangle with a front and a back facet) or a
:class:`BoomShape` (a prism). The beam model carries no panel widths or sail areas, so the shapes
come from a *layout* keyed by appendage name; :func:`goes_layout` gives the GOES-like structure's
(:func:`spinevo.structure.goes.goes_like_satellite`), and an appendage missing from the layout
gets the rectangle spanned by its beam nodes (:func:`panel_from_nodes`) when they are planar.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from spinevo.environment.optics import Optical, materials as _materials
from spinevo.errors import ParameterError, check

__all__ = ["FacetModel", "PanelShape", "BoomShape", "facets_from_structure", "goes_layout",
           "panel_from_nodes", "box_facets", "N_COLS"]

#: columns of :meth:`FacetModel.kernel_array`: area, normal (3), centroid (3), rho_s, rho_d,
#: alpha, thermal asymmetry f = (eps_front - eps_back)/(eps_front + eps_back), two_sided flag,
#: centroid x normal (3, precomputed for the torque sum)
N_COLS = 15


@dataclass(frozen=True, eq=False)
class FacetModel:
    """Facets in the body frame B.

    Attributes
    ----------
    area : ndarray (n,)
        [m^2], > 0.
    normal_B : ndarray (n, 3)
        Outward unit normals of the front sides.
    centroid_B : ndarray (n, 3)
        Centroids relative to the system centre of mass [m].
    rho_s, rho_d : ndarray (n,)
        Specular and diffuse reflectances of the front side (the back of a ``two_sided`` facet
        has the same).
    emis_front, emis_back : ndarray (n,)
        Emissivities of the side that faces ``normal_B`` and of the opposite side; the absorbed
        flux is re-emitted from the two sides in proportion to them. A facet of a closed body
        (bus face) has ``emis_back = 0``: its heat leaves through its own face.
    two_sided : ndarray (n,) of bool
        True: the facet is also lit from behind (a thin sheet given as one facet).
    labels : tuple of str
        Which part each facet belongs to (e.g. ``"bus+x"``, ``"solar_array.front"``).
    vertices_B : ndarray (n, 4, 3) or None
        Corners of each (quadrilateral) facet [m], counter-clockwise about ``normal_B``; the
        geometry self-shadowing needs (:mod:`spinevo.environment.shadowing`). The builders of this
        module fill them; None for facets given by area, normal and centroid only.
    """

    area: np.ndarray
    normal_B: np.ndarray
    centroid_B: np.ndarray
    rho_s: np.ndarray
    rho_d: np.ndarray
    emis_front: np.ndarray
    emis_back: np.ndarray
    two_sided: np.ndarray
    labels: tuple = field(default=())
    vertices_B: np.ndarray | None = None

    def __post_init__(self) -> None:
        a = np.asarray(self.area, float).reshape(-1)
        n = a.size
        nrm = np.asarray(self.normal_B, float).reshape(n, 3)
        c = np.asarray(self.centroid_B, float).reshape(n, 3)
        check(n >= 1 and bool(np.all(np.isfinite(a)) and np.all(a > 0)), "facets.area", self.area,
              "one or more finite areas > 0 [m^2]")
        norms = np.linalg.norm(nrm, axis=1)
        check(bool(np.all(np.abs(norms - 1.0) < 1e-9)), "facets.normal_B", norms, "unit normals")
        check(bool(np.all(np.isfinite(c))), "facets.centroid_B", "non-finite", "finite centroids [m]")
        arrs = {}
        for name in ("rho_s", "rho_d", "emis_front", "emis_back"):
            v = np.broadcast_to(np.asarray(getattr(self, name), float), (n,)).copy()
            check(bool(np.all((v >= 0) & (v <= 1))), f"facets.{name}", v, "values in [0, 1]")
            arrs[name] = v
        check(bool(np.all(arrs["rho_s"] + arrs["rho_d"] <= 1 + 1e-15)), "facets.rho_s + rho_d",
              arrs["rho_s"] + arrs["rho_d"], "at most 1")
        two = np.broadcast_to(np.asarray(self.two_sided, bool), (n,)).copy()
        labels = tuple(self.labels) if self.labels else tuple("" for _ in range(n))
        check(len(labels) == n, "facets.labels", len(labels), f"{n} labels")
        object.__setattr__(self, "area", a)
        object.__setattr__(self, "normal_B", nrm / norms[:, None])
        object.__setattr__(self, "centroid_B", c)
        for k, v in arrs.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "two_sided", two)
        object.__setattr__(self, "labels", labels)
        if self.vertices_B is not None:
            v = np.asarray(self.vertices_B, float)
            check(v.shape == (n, 4, 3) and bool(np.all(np.isfinite(v))), "facets.vertices_B", v.shape,
                  f"finite corners of shape ({n}, 4, 3) [m]")
            object.__setattr__(self, "vertices_B", np.ascontiguousarray(v))

    @property
    def n(self) -> int:
        """Number of facets."""
        return int(self.area.size)

    @property
    def alpha(self) -> np.ndarray:
        """Absorptance 1 - rho_s - rho_d, shape (n,)."""
        return np.clip(1.0 - self.rho_s - self.rho_d, 0.0, 1.0)

    @property
    def thermal_asymmetry(self) -> np.ndarray:
        """f = (eps_front - eps_back)/(eps_front + eps_back) (0 when both vanish), shape (n,)."""
        s = self.emis_front + self.emis_back
        return np.where(s > 0, (self.emis_front - self.emis_back) / np.where(s > 0, s, 1.0), 0.0)

    def kernel_array(self) -> np.ndarray:
        """The facets as one C-contiguous (n, :data:`N_COLS`) float array for the compiled kernel."""
        return np.ascontiguousarray(np.column_stack([
            self.area, self.normal_B, self.centroid_B, self.rho_s, self.rho_d, self.alpha,
            self.thermal_asymmetry, self.two_sided.astype(float), np.cross(self.centroid_B, self.normal_B)]))

    def total_area(self) -> float:
        """Sum of the facet areas [m^2]."""
        return float(self.area.sum())

    @classmethod
    def concatenate(cls, parts) -> "FacetModel":
        """One model holding the facets of ``parts`` (sequence of FacetModel) in order."""
        parts = list(parts)
        cat = {k: np.concatenate([np.atleast_1d(getattr(p, k)) for p in parts], axis=0)
               for k in ("area", "normal_B", "centroid_B", "rho_s", "rho_d", "emis_front", "emis_back", "two_sided")}
        verts = None
        if all(p.vertices_B is not None for p in parts):
            verts = np.concatenate([p.vertices_B for p in parts], axis=0)
        return cls(**cat, labels=tuple(lab for p in parts for lab in p.labels), vertices_B=verts)

    def transformed(self, dcm, origin) -> "FacetModel":
        """The facets in another frame: ``x' = dcm @ (x - origin)`` for centroids, ``dcm @ n`` for normals."""
        dcm = np.asarray(dcm, float)
        origin = np.asarray(origin, float)
        verts = None if self.vertices_B is None else (self.vertices_B - origin) @ dcm.T
        return FacetModel(self.area, self.normal_B @ dcm.T, (self.centroid_B - origin) @ dcm.T, self.rho_s,
                          self.rho_d, self.emis_front, self.emis_back, self.two_sided, self.labels, verts)


def _one(area, normal, centroid, opt: Optical, emis_back: float, label: str, two_sided=False,
         corners=None) -> FacetModel:
    return FacetModel(np.array([area]), np.array([normal], float), np.array([centroid], float), opt.rho_s,
                      opt.rho_d, opt.emissivity, emis_back, two_sided, (label,),
                      None if corners is None else np.asarray(corners, float)[None])


def _rectangle(center, normal, u, half_u: float, half_w: float) -> np.ndarray:
    """Corners (4, 3) of a rectangle, counter-clockwise about ``normal`` (u, w = normal x u in-plane)."""
    c, n, u = (np.asarray(x, float) for x in (center, normal, u))
    w = np.cross(n, u)
    return np.array([c - half_u * u - half_w * w, c + half_u * u - half_w * w, c + half_u * u + half_w * w,
                     c - half_u * u + half_w * w])


def box_facets(center, half_extents, opt: Optical, label: str = "bus") -> FacetModel:
    """The six outward faces of an axis-aligned box (heat leaves through each face: emis_back = 0)."""
    c = np.asarray(center, float)
    h = np.asarray(half_extents, float)
    parts = []
    for ax in range(3):
        o1, o2 = [i for i in range(3) if i != ax]
        area = 4.0 * h[o1] * h[o2]
        for sgn, tag in ((1.0, "+"), (-1.0, "-")):
            nrm = np.zeros(3)
            nrm[ax] = sgn
            e1 = np.zeros(3)
            e1[o1] = 1.0
            corners = _rectangle(c + h[ax] * nrm, nrm, e1, h[o1], h[o2])
            parts.append(_one(area, nrm, c + h[ax] * nrm, opt, 0.0, f"{label}{tag}{'xyz'[ax]}", corners=corners))
    return FacetModel.concatenate(parts)


@dataclass(frozen=True)
class PanelShape:
    """A flat rectangular panel, structure axes: a front facet (normal ``normal``) and a back one.

    Parameters
    ----------
    center : tuple of 3 floats
        Panel centre [m].
    normal : tuple of 3 floats
        Front normal (normalised on use).
    length_axis : tuple of 3 floats
        Direction of ``length`` in the panel plane (made orthogonal to ``normal``).
    length, width : float
        Sides [m], > 0.
    front, back : str
        Material names (see :mod:`spinevo.environment.optics`).
    """

    center: tuple
    normal: tuple
    length_axis: tuple
    length: float
    width: float
    front: str = "solar_cell"
    back: str = "panel_back"

    def facets(self, mats: dict, label: str) -> FacetModel:
        n = np.asarray(self.normal, float)
        check(n.shape == (3,) and np.linalg.norm(n) > 0, f"{label}.normal", self.normal, "a non-zero 3-vector")
        check(self.length > 0 and self.width > 0, f"{label}.length/width", (self.length, self.width), "sizes > 0 m")
        n = n / np.linalg.norm(n)
        f, b = _material(mats, self.front, f"{label}.front"), _material(mats, self.back, f"{label}.back")
        area = float(self.length * self.width)
        c = np.asarray(self.center, float)
        u = np.asarray(self.length_axis, float)
        u = u - (u @ n) * n
        check(np.linalg.norm(u) > 1e-12, f"{label}.length_axis", self.length_axis, "a direction not along the normal")
        u = u / np.linalg.norm(u)
        hl, hw = 0.5 * self.length, 0.5 * self.width
        return FacetModel.concatenate([
            _one(area, n, c, f, b.emissivity, f"{label}.front", corners=_rectangle(c, n, u, hl, hw)),
            _one(area, -n, c, b, f.emissivity, f"{label}.back", corners=_rectangle(c, -n, u, hl, hw))])


@dataclass(frozen=True)
class BoomShape:
    """A boom as a closed regular prism of ``n_sides`` flat faces (heat leaves through each face).

    Parameters
    ----------
    start, end : tuple of 3 floats
        Axis end points [m], structure axes.
    radius : float
        Circumradius of the prism [m].
    n_sides : int
        Number of lateral faces (>= 3); the end caps are omitted (area ~ radius^2, negligible).
    material : str
    """

    start: tuple
    end: tuple
    radius: float = 0.05
    n_sides: int = 4
    material: str = "cfrp"

    def facets(self, mats: dict, label: str) -> FacetModel:
        a = np.asarray(self.start, float)
        b = np.asarray(self.end, float)
        L = float(np.linalg.norm(b - a))
        check(L > 0 and self.radius > 0 and int(self.n_sides) >= 3, label, self,
              "a boom with distinct ends, radius > 0 and n_sides >= 3")
        e = (b - a) / L
        u = np.cross(e, [1.0, 0.0, 0.0])
        if np.linalg.norm(u) < 0.1:
            u = np.cross(e, [0.0, 0.0, 1.0])
        u /= np.linalg.norm(u)
        v = np.cross(e, u)
        m = int(self.n_sides)
        opt = _material(mats, self.material, f"{label}.material")
        side = 2.0 * self.radius * math.sin(math.pi / m)
        apothem = self.radius * math.cos(math.pi / m)
        parts = []
        for k in range(m):
            phi = 2.0 * math.pi * (k + 0.5) / m
            nrm = math.cos(phi) * u + math.sin(phi) * v
            ck = 0.5 * (a + b) + apothem * nrm
            parts.append(_one(side * L, nrm, ck, opt, 0.0, f"{label}.side{k}",
                              corners=_rectangle(ck, nrm, e, 0.5 * L, 0.5 * side)))
        return FacetModel.concatenate(parts)


def _material(mats: dict, name: str, key: str) -> Optical:
    if name not in mats:
        raise ParameterError(f"{key} = {name!r} is an unknown material; expected one of {sorted(mats)}")
    return mats[name]


def panel_from_nodes(nodes, *, front="solar_cell", back="panel_back", planar_tol=1e-6) -> PanelShape:
    """The rectangle spanned by planar beam nodes (their in-plane bounding box), structure axes.

    The normal is the nodes' least-variance direction, signed to have a non-negative largest
    component. Collinear or non-planar nodes raise ParameterError (give a layout entry instead).
    """
    X = np.asarray(nodes, float)
    c0 = X.mean(axis=0)
    _, s, Vt = np.linalg.svd(X - c0)
    scale = max(float(s[0]), 1e-300)
    check(s.size == 3 and s[1] > 1e-3 * scale and s[2] <= planar_tol * scale, "appendage nodes",
          f"singular values {np.round(s, 6).tolist()}", "planar, non-collinear nodes (else pass a layout entry)")
    u, w, n = Vt[0], Vt[1], Vt[2]
    if n[np.argmax(np.abs(n))] < 0:
        n = -n
    pu, pw = (X - c0) @ u, (X - c0) @ w
    center = c0 + 0.5 * (pu.max() + pu.min()) * u + 0.5 * (pw.max() + pw.min()) * w
    return PanelShape(tuple(center), tuple(n), tuple(u), float(pu.max() - pu.min()),
                      float(pw.max() - pw.min()), front, back)


def goes_layout(params=None, *, array_angle_deg: float | None = None, sail_area: float = 5.0,
                boom_radius: float = 0.05, boom_sides: int = 4, sail_front: str = "white_sail",
                sail_back: str = "black_sail") -> dict:
    """Shapes of the GOES-like structure's appendages, structure axes (see :mod:`spinevo.structure.goes`).

    Parameters
    ----------
    params : spinevo.structure.goes.GoesParameters, optional
        The structure's parameters (default: the defaults). The array panel turns with
        ``params.array_angle`` and the boom and sail sit at ``params.boom_offset``, as the beam
        model does, so optics and structure agree.
    array_angle_deg : float, optional
        Override of the array panel's angle about the wing's axis (+y) from the reference (cells
        facing +z) [deg]. Only the optical geometry turns then: the structure (and its inertia)
        keeps ``params.array_angle``. Default: ``params.array_angle``.
    sail_area : float
        Sail area [m^2] (GOES-like module: "~5 m^2 of film"); the sail is flat (GOES's is conical:
        an assumption), ``sail_width`` wide along x, lying in the plane of the boom and x, ending
        at the boom tip.
    boom_radius : float
        [m] (module: 50 mm radius tube).

    Returns
    -------
    dict
        ``{"solar_array": PanelShape, "solar_sail": [PanelShape, BoomShape]}``.
    """
    from spinevo.structure.goes import GoesParameters, wing_rotation

    p = GoesParameters() if params is None else params
    check(isinstance(p, GoesParameters), "params", p, "a spinevo.structure.goes.GoesParameters or None")
    if array_angle_deg is None:
        a = p.array_angle
    else:
        check(isinstance(array_angle_deg, (int, float)) and math.isfinite(array_angle_deg),
              "array_angle_deg", array_angle_deg, "a finite angle [deg]")
        a = math.radians(array_angle_deg)
    check(sail_area > 0, "sail_area", sail_area, "an area > 0 m^2")
    sy = p.bus_edges[1]
    n_arr = tuple(float(v) for v in wing_rotation(a)[:, 2])     # +z turned about +y: (sin a, 0, cos a)
    y0 = 0.5 * sy + p.yoke_length
    array = PanelShape((0.0, y0 + 0.5 * p.wing_length, 0.0), n_arr, (0.0, 1.0, 0.0), p.wing_length,
                       p.wing_width, "solar_cell", "panel_back")
    bx, bz = p.boom_offset
    root, tip = -0.5 * sy, -0.5 * sy - p.boom_length
    sail_len = sail_area / p.sail_width
    sail = PanelShape((bx, tip + 0.5 * sail_len, bz), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), sail_len,
                      p.sail_width, sail_front, sail_back)
    boom = BoomShape((bx, root, bz), (bx, tip, bz), boom_radius, boom_sides, "cfrp")
    return {"solar_array": array, "solar_sail": [sail, boom]}


def facets_from_structure(structure, layout: dict | None = None, *, optics: dict | None = None,
                          bus_material: str = "mli") -> FacetModel:
    """The facet model of ``structure`` in its principal body frame B.

    Parameters
    ----------
    structure : spinevo.structure.satellite.SatelliteStructure
    layout : dict, optional
        Appendage name -> a :class:`PanelShape`, a :class:`BoomShape` or a list of them (structure
        axes). Appendages not named get :func:`panel_from_nodes` of their beam nodes. Names not
        among the appendages raise ParameterError.
    optics : dict, optional
        Material overrides, as :func:`spinevo.environment.optics.materials` (a future
        ``[satellite.optics]`` table).
    bus_material : str

    Returns
    -------
    FacetModel
        Centroids relative to the system centre of mass, all vectors in B
        (``v_B = dcm_BS @ v_S`` from :meth:`SatelliteStructure.principal_inertia`).
    """
    mats = _materials(optics)
    layout = {} if layout is None else dict(layout)
    names = [a.name for a in structure.appendages]
    unknown = sorted(set(layout) - set(names))
    if unknown:
        raise ParameterError(f"facet layout names unknown appendage(s) {unknown}; the structure has {names}")
    parts = [box_facets(structure.bus.center, structure.bus.half_extents, _material(mats, bus_material, "bus_material"))]
    for app in structure.appendages:
        shapes = layout.get(app.name)
        if shapes is None:
            shapes = [panel_from_nodes(app.frame.nodes)]
        elif not isinstance(shapes, (list, tuple)):
            shapes = [shapes]
        for k, sh in enumerate(shapes):
            check(isinstance(sh, (PanelShape, BoomShape)), f"layout[{app.name!r}]", sh, "PanelShape or BoomShape")
            tag = app.name if len(shapes) == 1 else f"{app.name}.{'panel' if isinstance(sh, PanelShape) else 'boom'}{k}"
            parts.append(sh.facets(mats, tag))
    _, dcm_BS = structure.principal_inertia()
    return FacetModel.concatenate(parts).transformed(dcm_BS, structure.center_of_mass())

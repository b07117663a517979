"""The seed paper's two satellite beam models (asymmetric and symmetric), by name.

The seed paper (sec. 2.2, Table 4) gives only element counts, element lengths and overall
sizes; the connectivity below is our choice, made to match all three exactly:

* **Bus**: a wire-frame box one element wide in X and Y and two elements tall in Z (two
  stacked cubes of side L): 12 nodes on a 2 x 2 x 3 grid, 8 vertical elements (four
  columns of two) and 12 horizontal ones (a square ring of four at each of the three
  levels) = 20 elements.
* **Panel** (solar array): a flat ladder in the bus's mid-height plane z = L (normal Z),
  one element wide in X, extending away from the bus face along Y. It is attached along
  the bus's mid-level ring edge on that face (the *root edge*, two bus nodes shared):
  two rails of ``n_cells`` elements along Y plus ``n_cells`` cross members along X,
  i.e. 3 n_cells elements.

asymmetric (L = 0.35 m): bus 20 + one panel with 3 cells (9) = 29 elements; extent
X 0.35 x Y 1.40 x Z 0.70 m -- the seed's "about 0.35 x 1.4 x 0.70 m" exactly.

symmetric (L = 0.31 m): bus 20 + two panels with 2 cells (6 + 6) = 32 elements, on
opposite faces (+Y and -Y); extent X 0.31 x Y 1.55 x Z 0.62 m against the seed's
"0.35 x 1.6 x 0.62 m" (with all elements 0.31 m long X cannot be 0.35 m; 1.6 m is 5.2
elements, so 5 elements = 1.55 m; we read the seed's 0.35 as carried over from the
other model).

Every element has the same length L and the seed strip section (seed: "the same aluminium
strip"). Section orientation follows the Frame default rule: strip normal along global Z
for horizontal elements (so panel strips lie flat in the panel plane and flap out of
it) and along global X for vertical bus columns.

The frame is translated so that its centre of mass is the origin (seed sec. 3.2:
"Coordinate [0 0 0] is equivalent to the center of mass and origin").

Masses: by default the model is bare elements, as in the seed's FEM (eqs. 3-5 and
26-27 assemble element matrices only), giving a bus/panel mass ratio of 20/9 (asymmetric).
The seed's remark "Massbody >> Masspanel" can be honoured with ``bus_mass`` [kg], an
extra lumped mass spread equally over the 12 bus nodes (default 0).

Node 0 (``node1``) is the bus corner at the minimum x, y, z -- our reading of the seed's
"first node (Node 1)" plotted in its Figs 6-9 (the paper does not give its numbering).

References
----------
.. [1] Seed paper (AMOS 2019), sec. 2.2, sec. 3.2, Table 4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spinevo.errors import ParameterError, check
from spinevo.structure.frame import Frame
from spinevo.structure.material import SEED_MATERIAL, SEED_SECTION, Material, Section

__all__ = ["SEED_MODEL_NAMES", "SeedModel", "seed_model", "SEED_ELEMENT_LENGTH"]

SEED_MODEL_NAMES = ("asymmetric", "symmetric")

SEED_ELEMENT_LENGTH = {"asymmetric": 0.35, "symmetric": 0.31}
"""Element length L [m] of each model, seed Table 4."""

# panels per model: (direction along Y: +1 or -1, number of cells)
_PANELS = {"asymmetric": ((+1, 3),), "symmetric": ((+1, 2), (-1, 2))}


@dataclass(frozen=True, eq=False)
class SeedModel:
    """One of the seed's satellite models.

    Attributes
    ----------
    name : str
        "asymmetric" or "symmetric".
    frame : Frame
        The whole structure, centre of mass at the origin.
    element_length : float
        L [m] (all elements).
    bus_nodes : tuple of int
        The 12 bus nodes (including the root-edge nodes shared with the panels).
    panel_nodes : tuple of tuple of int
        Per panel, its own nodes (excluding the shared root-edge nodes), ordered from
        the root outwards, x = min before x = max at each station.
    root_nodes : tuple of int
        One attachment node per panel: the root-edge node at the smaller x.
    root_edges : tuple of tuple of int
        Per panel, both bus nodes of the root edge (a clamped panel needs both).
    bus_elements : tuple of int
        Element indices of the bus (20).
    panel_elements : tuple of tuple of int
        Element indices of each panel.
    node1 : int
        The node we take as the seed's "Node 1" (Figs 6-9): 0, a bus corner.
    description : str
    bus_mass : float
        Extra lumped mass on the bus nodes [kg] (0 = bare elements).
    """

    name: str
    frame: Frame
    element_length: float
    bus_nodes: tuple[int, ...]
    panel_nodes: tuple[tuple[int, ...], ...]
    root_nodes: tuple[int, ...]
    root_edges: tuple[tuple[int, int], ...]
    bus_elements: tuple[int, ...]
    panel_elements: tuple[tuple[int, ...], ...]
    node1: int
    description: str
    bus_mass: float = 0.0

    @property
    def n_panels(self) -> int:
        """Number of panels."""
        return len(self.panel_nodes)

    def extent(self) -> np.ndarray:
        """Overall size of the undeformed structure along X, Y, Z [m], shape (3,)."""
        return np.ptp(self.frame.nodes, axis=0)

    def panel_frame(self, k: int) -> Frame:
        """Panel k alone as a Frame (no lumped masses).

        Nodes: the two root-edge nodes first (indices 0 and 1; 0 is ``root_nodes[k]``),
        then ``panel_nodes[k]`` in order. Positions are those of the whole model (CoM
        of the whole structure at the origin).
        """
        check(isinstance(k, (int, np.integer)) and 0 <= k < self.n_panels, "k", k, f"a panel index in [0, {self.n_panels - 1}]")
        order = list(self.root_edges[k]) + list(self.panel_nodes[k])
        local = {g: i for i, g in enumerate(order)}
        el = np.array([[local[int(a)], local[int(b)]] for a, b in self.frame.elements[list(self.panel_elements[k])]])
        return Frame(
            nodes=self.frame.nodes[order],
            elements=el,
            material=self.frame.material,
            section=self.frame.section,
            element_up=self.frame.element_up[list(self.panel_elements[k])],
            names=None if self.frame.names is None else tuple(self.frame.names[g] for g in order),
        )


def seed_model(
    name: str,
    *,
    bus_mass: float = 0.0,
    material: Material = SEED_MATERIAL,
    section: Section = SEED_SECTION,
) -> SeedModel:
    """Build one of the seed paper's satellite models by name.

    Parameters
    ----------
    name : str
        One of :data:`SEED_MODEL_NAMES` ("asymmetric": bus + one panel, 29 elements,
        L = 0.35 m; "symmetric": bus + two panels, 32 elements, L = 0.31 m).
    bus_mass : float, optional
        Extra lumped mass [kg] spread equally over the 12 bus nodes (>= 0; default 0,
        bare elements as in the seed's FEM).
    material, section : optional
        Default: the seed's aluminium strip (Table 4).

    Returns
    -------
    SeedModel

    Raises
    ------
    spinevo.errors.ParameterError
        Unknown name (the message lists the known names) or negative bus_mass.
    """
    if name not in SEED_MODEL_NAMES:
        raise ParameterError(f"seed model name = {name!r} is unknown: expected one of {SEED_MODEL_NAMES}")
    ok = isinstance(bus_mass, (int, float)) and math.isfinite(bus_mass)
    check(ok and bus_mass >= 0.0, "bus_mass", bus_mass, "a finite mass >= 0 kg")
    L = SEED_ELEMENT_LENGTH[name]

    nodes: list[tuple[float, float, float]] = []
    names: list[str] = []
    index: dict[tuple[int, int, int], int] = {}

    def node(i: int, j: int, k: int, label: str) -> int:
        index[(i, j, k)] = len(nodes)
        nodes.append((i * L, j * L, k * L))
        names.append(label)
        return index[(i, j, k)]

    # bus: grid i, j in {0, 1}, k in {0, 1, 2}; node 0 is the corner (0, 0, 0)
    for k in range(3):
        for j in range(2):
            for i in range(2):
                node(i, j, k, f"bus[{i},{j},{k}]")
    elements: list[tuple[int, int]] = []
    for i in range(2):
        for j in range(2):
            for k in range(2):
                elements.append((index[(i, j, k)], index[(i, j, k + 1)]))
    for k in range(3):
        ring = [(0, 0), (1, 0), (1, 1), (0, 1)]
        for a, b in zip(ring, ring[1:] + ring[:1]):
            elements.append((index[(a[0], a[1], k)], index[(b[0], b[1], k)]))
    bus_elements = tuple(range(len(elements)))
    bus_nodes = tuple(range(len(nodes)))

    panel_nodes, panel_elements, root_edges = [], [], []
    for p, (direction, cells) in enumerate(_PANELS[name]):
        j_root = 1 if direction > 0 else 0
        root = (index[(0, j_root, 1)], index[(1, j_root, 1)])
        own, els = [], []
        prev = root
        for c in range(1, cells + 1):
            j = j_root + direction * c
            a = node(0, j, 1, f"panel{p}[0,{c}]")
            b = node(1, j, 1, f"panel{p}[1,{c}]")
            own += [a, b]
            for q, r in ((prev[0], a), (prev[1], b), (a, b)):
                els.append(len(elements))
                elements.append((q, r))
            prev = (a, b)
        panel_nodes.append(tuple(own))
        panel_elements.append(tuple(els))
        root_edges.append(root)

    xyz = np.array(nodes)
    n_nodes = xyz.shape[0]
    node_masses = None
    if bus_mass > 0.0:
        node_masses = np.zeros(n_nodes)
        node_masses[list(bus_nodes)] = bus_mass / len(bus_nodes)
    frame0 = Frame(xyz, np.array(elements), material, section, names=tuple(names), node_masses=node_masses)
    frame = frame0.translated(-frame0.center_of_mass())

    n_el = frame.n_elements
    size = np.ptp(frame.nodes, axis=0)
    description = (
        f"seed {name} model: wire-frame box bus (1 x 1 x 2 cells of L = {L} m, 20 elements) + "
        f"{len(panel_nodes)} flat ladder panel(s) in the mid-height plane along "
        f"{'+Y' if len(panel_nodes) == 1 else '+Y and -Y'} ({', '.join(str(len(e)) for e in panel_elements)} elements); "
        f"{n_el} elements, {n_nodes} nodes, extent {size[0]:.2f} x {size[1]:.2f} x {size[2]:.2f} m, "
        f"mass {frame.mass():.4f} kg (bus lumped mass {bus_mass} kg); CoM at the origin"
    )
    return SeedModel(
        name=name,
        frame=frame,
        element_length=L,
        bus_nodes=bus_nodes,
        panel_nodes=tuple(panel_nodes),
        root_nodes=tuple(r[0] for r in root_edges),
        root_edges=tuple(root_edges),
        bus_elements=bus_elements,
        panel_elements=tuple(panel_elements),
        node1=0,
        description=description,
        bus_mass=float(bus_mass),
    )

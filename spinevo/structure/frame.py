"""A 3D frame of Euler-Bernoulli beam elements: geometry, assembly, rigid-body properties.

References
----------
.. [1] J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, 1968, ch. 6 and 11
   (assembly by direction cosines).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from spinevo.errors import check
from spinevo.structure.beam import beam_element_matrices, default_up, element_rotation
from spinevo.structure.material import Material, Section

__all__ = ["Frame", "segment_inertia"]

_COMPONENTS = {"ux": 0, "uy": 1, "uz": 2, "thx": 3, "thy": 4, "thz": 5}


def _frozen_array(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


def segment_inertia(p1: np.ndarray, p2: np.ndarray, mass: float) -> np.ndarray:
    """Inertia tensor about the origin of a uniform straight line mass from p1 to p2.

    Parameters
    ----------
    p1, p2 : ndarray, shape (3,)
        End points [m].
    mass : float
        Mass of the segment [kg].

    Returns
    -------
    I : ndarray, shape (3, 3)
        [kg m^2].

    Notes
    -----
    S = int r r^T dm = m [(p1 p1^T + p2 p2^T)/3 + (p1 p2^T + p2 p1^T)/6],
    I = tr(S) 1 - S.
    """
    p1 = np.asarray(p1, dtype=float)
    p2 = np.asarray(p2, dtype=float)
    S = mass * ((np.outer(p1, p1) + np.outer(p2, p2)) / 3.0 + (np.outer(p1, p2) + np.outer(p2, p1)) / 6.0)
    return np.trace(S) * np.eye(3) - S


@dataclass(frozen=True, eq=False, repr=False)
class Frame:
    """An immutable frame structure of identical-section Euler-Bernoulli elements.

    Parameters
    ----------
    nodes : array_like, shape (n, 3)
        Node positions [m].
    elements : array_like of int, shape (m, 2)
        Node indices of each element (node 1 -> node 2 defines local x).
    material : Material
    section : Section
    element_up : array_like, shape (m, 3), optional
        Reference "up" vector of each element (the strip normal, local z, is the part of
        it perpendicular to the element). Default rule (:func:`spinevo.structure.beam.default_up`):
        global Z, or global X for vertical elements. Stored resolved, so a rotated or
        translated frame keeps its section orientation.
    names : sequence of str, shape (n,), optional
        Node labels (documentation only; not part of the digest).
    node_masses : array_like, shape (n,), optional
        Lumped point masses added at nodes [kg] (>= 0). Default none.
    node_inertias : array_like, shape (n, 3, 3), optional
        Lumped rotary inertias about each node in global axes [kg m^2] (symmetric PSD).

    Raises
    ------
    spinevo.errors.ParameterError
        Bad shapes, non-finite coordinates, node indices out of range, an element joining
        a node to itself or of zero length, duplicate elements, an up vector parallel to
        its element, a disconnected frame or unused nodes, negative lumped masses.

    Notes
    -----
    Global DOF index of component c (0..5 = ux, uy, uz, thx, thy, thz) of node i is
    6 i + c.
    """

    nodes: np.ndarray
    elements: np.ndarray
    material: Material
    section: Section
    element_up: np.ndarray | None = None
    names: tuple[str, ...] | None = None
    node_masses: np.ndarray | None = None
    node_inertias: np.ndarray | None = None
    _rotations: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        check(nodes.ndim == 2 and nodes.shape[1] == 3 and nodes.shape[0] >= 2, "nodes", nodes.shape, "shape (n, 3) with n >= 2")
        check(bool(np.all(np.isfinite(nodes))), "nodes", "array", "finite coordinates [m]")
        n = nodes.shape[0]
        elements = np.asarray(self.elements)
        check(
            elements.ndim == 2 and elements.shape[1] == 2 and elements.shape[0] >= 1,
            "elements",
            elements.shape,
            "shape (m, 2) with m >= 1",
        )
        check(np.issubdtype(elements.dtype, np.integer), "elements", str(elements.dtype), "integer node indices")
        elements = elements.astype(np.int64)
        bad = np.flatnonzero((elements < 0).any(axis=1) | (elements >= n).any(axis=1))
        check(bad.size == 0, f"elements[{bad[:1].tolist()}]", elements[bad[:1]].tolist(), f"node indices in [0, {n - 1}]")
        self_loop = np.flatnonzero(elements[:, 0] == elements[:, 1])
        check(self_loop.size == 0, f"elements[{self_loop[:1].tolist()}]", elements[self_loop[:1]].tolist(), "two different nodes")
        lengths = np.linalg.norm(nodes[elements[:, 1]] - nodes[elements[:, 0]], axis=1)
        scale = max(float(np.ptp(nodes, axis=0).max()), 1e-300)
        short = np.flatnonzero(lengths <= 1e-12 * scale)
        check(short.size == 0, f"element {short[:1].tolist()} length", lengths[short[:1]].tolist(), "a length > 0 m (two coincident nodes)")
        keys = np.sort(elements, axis=1)
        uniq = np.unique(keys, axis=0)
        check(uniq.shape[0] == keys.shape[0], "elements", "duplicates", "each node pair joined by at most one element")
        _check_connected(n, elements)

        if self.element_up is None:
            x_hat = (nodes[elements[:, 1]] - nodes[elements[:, 0]]) / lengths[:, None]
            up = np.array([default_up(x) for x in x_hat])
        else:
            up = np.asarray(self.element_up, dtype=float)
            check(up.shape == elements.shape[:1] + (3,), "element_up", up.shape, f"shape ({elements.shape[0]}, 3)")
        rotations = np.array([element_rotation(nodes[i], nodes[j], u) for (i, j), u in zip(elements, up)])

        names = self.names
        if names is not None:
            names = tuple(str(s) for s in names)
            check(len(names) == n, "names", len(names), f"{n} node names")
        masses = self.node_masses
        if masses is not None:
            masses = np.asarray(masses, dtype=float)
            check(masses.shape == (n,), "node_masses", masses.shape, f"shape ({n},)")
            check(bool(np.all(np.isfinite(masses)) and np.all(masses >= 0)), "node_masses", "array", "finite masses >= 0 kg")
        inertias = self.node_inertias
        if inertias is not None:
            inertias = np.asarray(inertias, dtype=float)
            check(inertias.shape == (n, 3, 3), "node_inertias", inertias.shape, f"shape ({n}, 3, 3)")
            check(bool(np.all(np.isfinite(inertias))), "node_inertias", "array", "finite values [kg m^2]")
            check(bool(np.allclose(inertias, np.swapaxes(inertias, 1, 2))), "node_inertias", "array", "symmetric 3x3 tensors")
            check(
                bool(np.all(np.linalg.eigvalsh(inertias) >= -1e-12 * max(np.abs(inertias).max(), 1e-300))),
                "node_inertias",
                "array",
                "positive semi-definite tensors",
            )

        object.__setattr__(self, "nodes", _frozen_array(nodes))
        object.__setattr__(self, "elements", _frozen_array(elements))
        object.__setattr__(self, "element_up", _frozen_array(up))
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "node_masses", None if masses is None else _frozen_array(masses))
        object.__setattr__(self, "node_inertias", None if inertias is None else _frozen_array(inertias))
        object.__setattr__(self, "_rotations", _frozen_array(rotations))

    def __repr__(self) -> str:
        return (
            f"Frame(n_nodes={self.n_nodes}, n_elements={self.n_elements}, mass={self.mass():.6g} kg, "
            f"digest={self.digest()[:12]})"
        )

    # ------------------------------------------------------------------ sizes, indexing
    @property
    def n_nodes(self) -> int:
        """Number of nodes n."""
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        """Number of elements m."""
        return int(self.elements.shape[0])

    @property
    def n_dof(self) -> int:
        """Number of DOFs, 6 n."""
        return 6 * self.n_nodes

    def dof(self, node: int, comp: int | str) -> int:
        """Global DOF index 6*node + comp (comp 0..5 or 'ux','uy','uz','thx','thy','thz')."""
        if isinstance(comp, str):
            check(comp in _COMPONENTS, "comp", comp, f"one of {tuple(_COMPONENTS)}")
            comp = _COMPONENTS[comp]
        check(isinstance(comp, (int, np.integer)) and 0 <= comp < 6, "comp", comp, "an integer in 0..5")
        check(isinstance(node, (int, np.integer)) and 0 <= node < self.n_nodes, "node", node, f"an index in [0, {self.n_nodes - 1}]")
        return 6 * int(node) + int(comp)

    def node_dofs(self, nodes) -> tuple[int, ...]:
        """All six global DOF indices of each node in ``nodes`` (e.g. to clamp them)."""
        return tuple(self.dof(int(i), c) for i in np.atleast_1d(nodes) for c in range(6))

    def element_lengths(self) -> np.ndarray:
        """Element lengths [m], shape (m,)."""
        return np.linalg.norm(self.nodes[self.elements[:, 1]] - self.nodes[self.elements[:, 0]], axis=1)

    def element_rotations(self) -> np.ndarray:
        """Direction-cosine matrices global -> element axes, shape (m, 3, 3) (rows x, y, z)."""
        return np.array(self._rotations)

    # ------------------------------------------------------------------ assembly
    def assemble(self) -> tuple[np.ndarray, np.ndarray]:
        """Global stiffness and consistent mass matrices.

        Returns
        -------
        K, M : ndarray, shape (6n, 6n)
            Dense float64, global axes; M includes the lumped node masses/inertias.

        Notes
        -----
        K = sum_e A_e^T T_e^T K_e T_e A_e (same for M), T_e = diag(R_e, R_e, R_e, R_e).
        """
        ndof = self.n_dof
        K = np.zeros((ndof, ndof))
        M = np.zeros((ndof, ndof))
        same = {}  # elements of equal length and orientation (a uniform mesh) share their matrices
        for (i, j), L, R in zip(self.elements, self.element_lengths(), self._rotations):
            key = (float(L), np.asarray(R, dtype=float).tobytes())
            if key not in same:
                same[key] = beam_element_matrices(float(L), self.material, self.section, orientation=R)
            Ke, Me = same[key]
            for a, ka in ((6 * i, 0), (6 * j, 6)):  # the four 6x6 blocks (node i, node j)
                for b, kb in ((6 * i, 0), (6 * j, 6)):
                    K[a : a + 6, b : b + 6] += Ke[ka : ka + 6, kb : kb + 6]
                    M[a : a + 6, b : b + 6] += Me[ka : ka + 6, kb : kb + 6]
        if self.node_masses is not None:
            for i, m in enumerate(self.node_masses):
                M[6 * i : 6 * i + 3, 6 * i : 6 * i + 3] += m * np.eye(3)
        if self.node_inertias is not None:
            for i, J in enumerate(self.node_inertias):
                M[6 * i + 3 : 6 * i + 6, 6 * i + 3 : 6 * i + 6] += J
        # symmetrise the round-off of the transformation products
        return 0.5 * (K + K.T), 0.5 * (M + M.T)

    # ------------------------------------------------------------------ rigid-body properties
    def element_masses(self) -> np.ndarray:
        """Element masses rho A L [kg], shape (m,)."""
        return self.material.rho * self.section.area * self.element_lengths()

    def mass(self) -> float:
        """Total mass [kg]: sum of rho A L over elements plus lumped node masses."""
        total = float(self.element_masses().sum())
        if self.node_masses is not None:
            total += float(self.node_masses.sum())
        return total

    def center_of_mass(self) -> np.ndarray:
        """Centre of mass [m], shape (3,)."""
        p = self.nodes
        e = self.elements
        m_e = self.element_masses()
        s = (m_e[:, None] * 0.5 * (p[e[:, 0]] + p[e[:, 1]])).sum(axis=0)
        if self.node_masses is not None:
            s = s + (self.node_masses[:, None] * p).sum(axis=0)
        return s / self.mass()

    def inertia(self, about=None) -> np.ndarray:
        """Inertia tensor of the undeformed frame as a rigid body [kg m^2], global axes.

        Parameters
        ----------
        about : array_like, shape (3,), optional
            Reference point [m]; default the centre of mass.

        Returns
        -------
        I : ndarray, shape (3, 3)

        Notes
        -----
        This is the rigid-body inertia implied by the assembled mass matrix, i.e.
        Phi^T M Phi for the three rigid rotation fields (u = e_k x (r - c), theta = e_k):
        for each element the line-mass inertia of the segment (exact, because cubic
        Hermite interpolation reproduces rigid motion) plus the torsional rotary inertia
        rho Ip L x_hat x_hat^T, plus lumped node masses and inertias. Euler-Bernoulli
        elements carry no bending rotary inertia, so the section's own rho I L terms
        about the two transverse axes are absent (relative size ~ (b / L)^2 / 12 per
        element: below 3e-4 for the seed strip).
        """
        c = self.center_of_mass() if about is None else np.asarray(about, dtype=float)
        check(c.shape == (3,) and bool(np.all(np.isfinite(c))), "about", about, "a finite point (3,) [m]")
        p = self.nodes - c
        I = np.zeros((3, 3))
        rho_Ip = self.material.rho * self.section.Ip
        for (i, j), m, L, R in zip(self.elements, self.element_masses(), self.element_lengths(), self._rotations):
            I += segment_inertia(p[i], p[j], float(m))
            I += rho_Ip * float(L) * np.outer(R[0], R[0])
        if self.node_masses is not None:
            for m, r in zip(self.node_masses, p):
                I += m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
        if self.node_inertias is not None:
            I += self.node_inertias.sum(axis=0)
        return 0.5 * (I + I.T)

    def rigid_body_modes(self, about=None) -> np.ndarray:
        """The six rigid-body displacement fields, shape (6n, 6).

        Columns 0-2: unit translations along X, Y, Z; columns 3-5: unit (small) rotations
        about X, Y, Z through ``about`` (default the centre of mass).
        """
        c = self.center_of_mass() if about is None else np.asarray(about, dtype=float)
        Phi = np.zeros((self.n_dof, 6))
        r = self.nodes - c
        for k in range(3):
            e = np.eye(3)[k]
            Phi[k::6, k] = 1.0
            u = np.cross(e, r)
            for a in range(3):
                Phi[a::6, 3 + k] = u[:, a]
            Phi[3 + k :: 6, 3 + k] = 1.0
        return Phi

    # ------------------------------------------------------------------ derived frames, identity
    def _replace(self, **changes) -> "Frame":
        kw = dict(
            nodes=self.nodes,
            elements=self.elements,
            material=self.material,
            section=self.section,
            element_up=self.element_up,
            names=self.names,
            node_masses=self.node_masses,
            node_inertias=self.node_inertias,
        )
        kw.update(changes)
        return Frame(**kw)

    def translated(self, offset) -> "Frame":
        """The same frame moved rigidly by ``offset`` (3,) [m]."""
        offset = np.asarray(offset, dtype=float)
        check(offset.shape == (3,) and bool(np.all(np.isfinite(offset))), "offset", offset, "a finite 3-vector [m]")
        return self._replace(nodes=self.nodes + offset)

    def rotated(self, R, about=None) -> "Frame":
        """The same frame rotated rigidly by the rotation matrix R (3,3) about ``about`` (default origin).

        Node positions, element up vectors and lumped inertias rotate together, so the
        rotated frame is physically the same structure (same frequencies, I' = R I R^T).
        """
        R = np.asarray(R, dtype=float)
        check(
            R.shape == (3, 3) and bool(np.allclose(R @ R.T, np.eye(3), atol=1e-10)) and np.linalg.det(R) > 0,
            "R",
            "matrix",
            "a proper rotation matrix (3, 3)",
        )
        c = np.zeros(3) if about is None else np.asarray(about, dtype=float)
        nodes = (self.nodes - c) @ R.T + c
        up = self.element_up @ R.T
        inert = None if self.node_inertias is None else R @ self.node_inertias @ R.T
        return self._replace(nodes=nodes, element_up=up, node_inertias=inert)

    def digest(self) -> str:
        """Stable sha256 hex digest of geometry, connectivity, section orientation, material, section and lumped masses."""
        h = hashlib.sha256()
        h.update(b"spinevo.Frame.v1")
        for arr in (self.nodes, self.element_up):
            h.update(np.ascontiguousarray(arr, dtype="<f8").tobytes())
        h.update(np.ascontiguousarray(self.elements, dtype="<i8").tobytes())
        m, s = self.material, self.section
        h.update(repr((m.E, m.G, m.rho, s.width, s.thickness)).encode())
        for arr in (self.node_masses, self.node_inertias):
            h.update(b"none" if arr is None else np.ascontiguousarray(arr, dtype="<f8").tobytes())
        return h.hexdigest()


def _check_connected(n: int, elements: np.ndarray) -> None:
    parent = list(range(n))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for i, j in elements:
        ri, rj = find(int(i)), find(int(j))
        if ri != rj:
            parent[ri] = rj
    used = np.zeros(n, dtype=bool)
    used[elements.ravel()] = True
    unused = np.flatnonzero(~used)
    check(unused.size == 0, "nodes", f"node(s) {unused[:5].tolist()} not in any element", "every node used by an element")
    roots = {find(i) for i in range(n)}
    check(len(roots) == 1, "elements", f"{len(roots)} disconnected parts", "a connected frame (one part)")

"""The reduced flexible satellite without a clock: point clouds, Craig–Bampton bases, mass properties.

numpy only: everything here is shared by the quasi-static solve (:mod:`spinevo.appendage.quasistatic`),
the steady deformed spin (:mod:`spinevo.appendage.steady`) and the Exudyn model that integrates it
(:mod:`spinevo.flexible.model`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg

from spinevo.appendage.pointcloud import PointCloud, point_cloud
from spinevo.structure.reduction import CraigBamptonBasis

__all__ = ["AppendageModel", "ReducedSatellite", "reduce_appendage", "reduce_satellite"]


@dataclass(frozen=True, eq=False)
class AppendageModel:
    """Reduced appendage: point cloud, CB basis and reduced matrices (numpy only).

    Attributes
    ----------
    cloud : PointCloud
    basis : CraigBamptonBasis
    Psi : ndarray, shape (3 n_p, n_r)
        Mode basis at the points (``cloud.T @ basis.Phi``).
    K_red, M_red : ndarray, shape (n_r, n_r)
        Reduced stiffness (hinge block zero) and mass.
    """

    cloud: PointCloud
    basis: CraigBamptonBasis
    Psi: np.ndarray
    K_red: np.ndarray
    M_red: np.ndarray

    @property
    def n_hinge(self) -> int:
        return self.basis.n_hinge

    @property
    def n_red(self) -> int:
        return self.Psi.shape[1]


@dataclass(frozen=True, eq=False)
class ReducedSatellite:
    """The reduced flexible satellite: its structure, one :class:`AppendageModel` per appendage
    and the model's own mass properties, in the structure axes S (numpy only).

    Every function of the flexible model takes this one object (it carries its ``structure``);
    make it once with :func:`reduce_satellite` and reuse it.
    """

    structure: object
    appendages: tuple
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray

    @cached_property
    def first_appendage_frequency(self) -> float:
        """Lowest natural frequency [rad/s] of any appendage on its hinge (initial joint stiffness,
        bus fixed); computed once per object (the instance is frozen, the cache is its ``__dict__``)."""
        w_min = np.inf
        for app, am in zip(self.structure.appendages, self.appendages):
            K = am.K_red.copy()
            K[np.arange(am.n_hinge), np.arange(am.n_hinge)] += app.joint.initial_stiffness
            w2 = scipy.linalg.eigh(K, am.M_red, eigvals_only=True)
            w_min = min(w_min, math.sqrt(max(w2[0], 0.0)))
        return w_min


def reduce_appendage(app) -> AppendageModel:
    """Point cloud + Craig–Bampton basis of one :class:`Appendage` (cloud-consistent mass)."""
    cloud = point_cloud(app.frame)
    K, _ = app.frame.assemble()
    Mc = cloud.mass_matrix()
    basis = app.reduce(M=Mc)
    K_red, M_red = basis.reduced(K, Mc)
    K_red[:basis.n_hinge, :] = 0.0   # exactly zero in theory (rigid hinge rotation)
    K_red[:, :basis.n_hinge] = 0.0
    return AppendageModel(cloud=cloud, basis=basis, Psi=cloud.T @ basis.Phi, K_red=K_red,
                          M_red=M_red)


def reduce_satellite(structure) -> ReducedSatellite:
    """Reduce every appendage and collect the model's own mass properties.

    The returned inertia is that of the point clouds plus the bus, about the model's
    centre of mass, in S; it equals ``structure.inertia_B()`` to round-off.
    """
    apps = tuple(reduce_appendage(a) for a in structure.appendages)
    bus = structure.bus
    m = bus.mass + sum(float(a.cloud.masses.sum()) for a in apps)
    c = bus.mass * bus.center
    for a in apps:
        c = c + a.cloud.masses @ a.cloud.positions
    c = c / m
    d = bus.center - c
    J = bus.inertia + bus.mass * (d @ d * np.eye(3) - np.outer(d, d))
    for a in apps:
        r = a.cloud.positions - c
        J = J + np.einsum("p,pij->ij", a.cloud.masses,
                          np.einsum("pk,pk->p", r, r)[:, None, None] * np.eye(3)
                          - r[:, :, None] * r[:, None, :])
    return ReducedSatellite(structure=structure, appendages=apps, mass=float(m),
                            center_of_mass=c, inertia=0.5 * (J + J.T))

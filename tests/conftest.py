"""Shared pytest configuration: headless plotting, deterministic hypothesis profile."""

import os

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

from hypothesis import settings  # noqa: E402

# Physics properties are checked over many parameter sets; keep CI time bounded and reproducible.
settings.register_profile("spinevo", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("spinevo")


# ---------------------------------------------------------------------------------------------
# Shared fakes of the runner, result, stream and plot tests (plain helpers: `from conftest import`)
#
# synthetic_evolve is an independent scipy (DOP853) integration of Euler's equations with the
# energy sink of spinevo.evolve.sink and a viscous law P_d = κ θ² (θ from the major axis), so the
# Result layer and the runner are tested without the project's integrator; FakeScenario is a
# scenario with a free initial state, satisfying spinevo.run.assembly.RunnableScenario.

from dataclasses import dataclass  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

I_TEST = np.array([600.0, 800.0, 1000.0])  # kg m^2, triaxial, satisfies the triangle inequality
KAPPA = 0.3  # W rad^-2: this LAM tumbler crosses the separatrix and reaches I_d > 0.99 I_max in 400 s


def _quat_rate(q, w):
    """q̇ = ½ q ⊗ (0, ω_B) for the scalar-first q_BN (Schaub & Junkins 2018 eq. 3.104)."""
    return 0.5 * np.array([-q[1:] @ w, *(q[0] * w + np.cross(q[1:], w))])


def _sink_rhs(t, y, I_B, kappa, major):
    """Euler + kinematics + energy sink; plain numpy (the checked library functions are slower)."""
    omega, q = y[:3], y[3:7]
    H_B = I_B * omega
    H2 = H_B @ H_B
    theta = np.arccos(min(1.0, abs(H_B[major]) / np.sqrt(H2)))
    P = kappa * theta**2
    denom = (omega @ omega) * H2 - (H_B @ omega) ** 2
    tau = -(P / denom) * (omega * H2 - H_B * (H_B @ omega)) if denom > 1e-300 else np.zeros(3)
    delta = np.cross(tau, H_B) / H2
    omega_dot = (np.cross(H_B, omega) + tau) / I_B
    return np.concatenate([omega_dot, _quat_rate(q, omega + delta), [P]])


def synthetic_evolve(omega0_B, q0_BN, I_B, law, t_end, settings, *, t_save=None, external_torque=None):
    """Stand-in with the contract of ``spinevo.evolve.evolve``; ``law`` is a
    ``ViscousNutationLaw`` (its ``kappa`` in W/rad^2 is used with θ from the major axis)."""
    from spinevo.rigid.euler import angular_momentum_B, nutation_angle
    from spinevo.rotations import quat_to_dcm

    kappa = float(law.kappa)
    I_B = np.asarray(I_B, dtype=float)
    t_save = np.linspace(0.0, t_end, 11) if t_save is None else np.asarray(t_save, dtype=float)
    y0 = np.concatenate([omega0_B, q0_BN, [0.0]])
    sol = solve_ivp(_sink_rhs, (0.0, t_end), y0, method="DOP853", t_eval=t_save, rtol=1e-10,
                    atol=1e-12, args=(I_B, kappa, int(np.argmax(I_B))))
    omega, q = sol.y[:3].T, sol.y[3:7].T
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    theta = nutation_angle(omega, I_B)
    H_N = np.einsum("nji,nj->ni", quat_to_dcm(q), angular_momentum_B(omega, I_B))
    return SimpleNamespace(t=sol.t, omega_BN_B=omega, q_BN=q, P_d=kappa * theta**2,
                           E_diss=sol.y[7], H_N=H_N, status="ok" if sol.success else "error",
                           message=sol.message, stats={"n_steps": int(sol.nfev), "wall_s": 0.123})


@dataclass(frozen=True)
class FakeScenario:
    """A rigid viscous scenario with a free initial state ω0 (a real Scenario places H in the
    major-minor plane): the attributes of ``spinevo.run.assembly.RunnableScenario``."""

    name: str = "synthetic"
    digest: str = "0" * 64
    I_B: tuple = tuple(I_TEST)
    omega0: tuple = (0.5, 0.05, 0.3)
    t_end: float = 400.0
    n_save: int = 41
    kappa: float = KAPPA
    epoch_utc: str | None = "2014-06-01T00:00:00Z"
    source_file: str | None = None
    law: str = "viscous"
    flexible_windows: tuple = ()

    @property
    def dissipation(self):
        from spinevo.scenario import DissipationSpec

        if self.law == "viscous":
            return DissipationSpec("viscous", kappa=self.kappa)
        return DissipationSpec(self.law, table_points=2)

    @property
    def solver(self):
        from spinevo.scenario import SolverSpec

        return SolverSpec("full", 1e-10, 1e-12, self.t_end, self.t_end / (self.n_save - 1), None)

    @property
    def output(self):
        from spinevo.scenario import OutputSpec

        return OutputSpec(True, False, 2000)

    def initial_state(self):
        return np.array(self.omega0), np.array([1.0, 0.0, 0.0, 0.0])

    def structure(self):
        return None


def synthetic_result(n: int = 41, t_end: float = 400.0, *, scenario: FakeScenario | None = None):
    """The Result of ``synthetic_evolve`` on a FakeScenario (default: ``n`` saves over ``t_end``)."""
    from spinevo.dissipation.laws import ViscousNutationLaw
    from spinevo.result import Result
    from spinevo.run import assembly

    sc = scenario if scenario is not None else FakeScenario(t_end=t_end, n_save=n)
    omega0, q0 = sc.initial_state()
    traj = synthetic_evolve(omega0, q0, np.asarray(sc.I_B), ViscousNutationLaw(sc.kappa), sc.t_end, None,
                            t_save=assembly.save_times(sc))
    return Result.from_trajectory(traj, np.asarray(sc.I_B), scenario=sc, settings=assembly.solver_settings(sc))


# ---------------------------------------------------------------------------------------------
# One local Dask cluster (2 worker processes) for the tests that need one (table, sweep)

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def dask_client():
    from dask.distributed import Client

    from spinevo.sweep.engine import local_cluster

    with local_cluster(2) as cluster, Client(cluster) as client:
        yield client

"""A scenario's Bouc–Wen table in |H|: one row at the initial |H| where |H| is conserved, >= 2 rows
(and the varying_H refusal of one) where the caller says |H| can change."""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import spinevo.dissipation.table as dt
from spinevo.dissipation.laws import TabulatedLaw
from spinevo.run import assembly
from spinevo.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def built(tmp_path, monkeypatch):
    """Replace the node solves by a stub table (ones) and record what the builder is asked for."""
    monkeypatch.setenv("SPINEVO_CACHE", str(tmp_path))
    calls = []

    def fake_build(structure, H_grid, Id_grid, options, **kwargs):
        calls.append((np.asarray(H_grid), kwargs.get("varying_H")))
        I_B = np.asarray(structure.principal_inertia()[0], dtype=float)
        law = TabulatedLaw(H_grid, Id_grid, np.ones((len(H_grid), len(Id_grid))), I_B,
                           digest=dt.table_key(structure, H_grid, Id_grid, options))
        return dt.TableBuild(law, *(np.zeros((len(H_grid), len(Id_grid))),) * 4, wall_s=0.0)

    monkeypatch.setattr(dt, "build_table", fake_build)
    return calls


# goes8_detumble warns about its regime (tested in tests/run/test_assembly_regime.py)
@pytest.mark.filterwarnings("ignore:.*largest body rate of the initial tumble")
def test_conserved_H_gives_one_row_at_the_initial_H(built):
    scn = load_scenario(ROOT / "scenarios" / "goes8_detumble.toml")
    law = assembly.bouc_wen_law(scn, progress=None)
    (H, varying), = built
    H0 = np.linalg.norm(scn.I_B * scn.initial_state()[0])
    assert_allclose(H, [H0], rtol=1e-15)
    assert varying is False
    assert not law.depends_on_H


@pytest.mark.filterwarnings("ignore:.*largest body rate of the initial tumble")
def test_H_range_gives_rows_that_vary_with_H(built):
    scn = load_scenario(ROOT / "scenarios" / "goes8_detumble.toml")
    H0 = float(np.linalg.norm(scn.I_B * scn.initial_state()[0]))
    law = assembly.bouc_wen_law(scn, progress=None, H_range=(0.5 * H0, 2.0 * H0))
    (H, varying), = built
    assert varying is True and H.size >= 2 and np.any(np.isclose(H, H0, rtol=1e-15))
    assert_allclose([H[0], H[-1]], [0.5 * H0, 2.0 * H0], rtol=1e-15)
    law.require_H_dependence()  # does not raise: the law varies with |H|

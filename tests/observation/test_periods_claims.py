"""The period-recovery claims of validation/light_curves/periods_claims.py (run by its folder's
run.py); here they are loaded from the source checkout as the CLI loads validation scripts."""

import importlib.util
from pathlib import Path

import pytest

CLAIMS = Path(__file__).resolve().parents[2] / "validation" / "light_curves" / "periods_claims.py"


def _module():
    spec = importlib.util.spec_from_file_location("spinevo_validation_periods_claims", CLAIMS)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_claims_are_named_callables_in_both_modes():
    mod = _module()
    for fast in (True, False):
        items = mod.claims(fast)
        assert len(items) == 7 and all(isinstance(n, str) and callable(c) for n, c in items)


@pytest.mark.slow
@pytest.mark.parametrize("index", range(7))
def test_claim_holds_in_fast_mode(index):
    name, check = _module().claims(True)[index]
    check()

"""Every validation claim runs in its fast mode and writes what it promises.

Each ``validation/<claim>/run.py`` exposes ``main(fast=False, out=None)``; in fast mode it must
finish quickly and raise if its own physical claim fails (the claim's checks live in the script).
"""

import pytest

from spinevo.cli import load_validation, validation_names


@pytest.mark.parametrize("name", validation_names())
def test_validation_fast_mode(name, tmp_path):
    module = load_validation(name)
    module.main(fast=True, out=tmp_path)
    assert any(tmp_path.iterdir()), f"validation {name} wrote nothing to {tmp_path}"

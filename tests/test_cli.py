"""The console entry point: help, version, and clear errors for unknown names."""

import subprocess
import sys

import spinevo
from spinevo.cli import main, validation_names


def test_version_flag(capsys):
    try:
        main(["--version"])
    except SystemExit as exc:
        assert exc.code == 0
    assert spinevo.__version__ in capsys.readouterr().out


def test_help_lists_subcommands():
    out = subprocess.run([sys.executable, "-m", "spinevo.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0
    for word in ("validate", "bench"):
        assert word in out.stdout


def test_unknown_validation_is_a_clear_error(capsys):
    assert main(["validate", "no-such-claim"]) == 2
    err = capsys.readouterr().err
    assert "unknown validation 'no-such-claim'" in err
    assert "Traceback" not in err


def test_unknown_benchmark_is_a_clear_error(capsys):
    assert main(["bench", "no-such-bench"]) == 2
    assert "unknown benchmark 'no-such-bench'" in capsys.readouterr().err


def test_validation_folders_are_discovered():
    assert all("_" not in n for n in validation_names())


def test_failing_validation_claim_is_reported_with_exit_1(tmp_path, monkeypatch, capsys):
    """A claim that fails (AssertionError in its run.py) gives a one-line report and exit code 1."""
    folder = tmp_path / "always_fails"
    folder.mkdir()
    (folder / "run.py").write_text(
        "def main(fast=False, out=None):\n    raise AssertionError('claim X does not hold')\n")
    monkeypatch.setattr("spinevo.cli.validation_root", lambda: tmp_path)
    assert main(["validate", "always-fails", "--fast"]) == 1
    err = capsys.readouterr().err
    assert "validation always-fails FAILED: claim X does not hold" in err
    assert "Traceback" not in err

"""The README documents what the code does: quick-start commands, scenario keys, claims, benchmarks."""

import re
import shlex
from pathlib import Path

from spinevo.cli import benchmark_names, validation_names
from spinevo.scenario.schema import BEGIN_MARK, END_MARK, reference_markdown

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _command_after(marker: str) -> str:
    lines = README.splitlines()
    i = lines.index(marker)
    assert lines[i + 1].startswith("```"), f"{marker} must be followed by a fenced command"
    return lines[i + 2]


def test_scenario_key_reference_is_generated_from_the_schema():
    block = README.split(BEGIN_MARK, 1)[1].split(END_MARK, 1)[0]
    assert block.strip() == reference_markdown().strip(), \
        "regenerate: python -m spinevo.scenario.schema README.md"


def test_main_command_runs_a_shipped_scenario():
    cmd = _command_after("<!-- main-command -->")
    scenario = next(w for w in shlex.split(cmd.replace("&&", " ")) if w.endswith(".toml"))
    assert (ROOT / scenario).is_file(), f"README main command names a missing scenario {scenario}"


def test_test_command_is_what_ci_runs():
    cmd = _command_after("<!-- test-command -->")
    assert "pytest" in cmd
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "<!-- test-command -->" in ci, ".ci/run must read the README test command"


def test_every_validation_claim_is_documented():
    for name in validation_names():
        assert f"`{name}`" in README, f"validation {name} missing from the README table"


def test_every_benchmark_is_documented():
    for name in benchmark_names():
        assert re.search(rf"`{name}`", README), f"benchmark {name} missing from the README"


def test_gallery_images_exist():
    for path in re.findall(r"\]\((docs/gallery/[^)]+\.png)\)", README):
        assert (ROOT / path).is_file(), f"README gallery image {path} is missing"

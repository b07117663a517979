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


def test_readme_commands_install_the_locked_stack():
    """Both quick-start commands install with the lock, so a fresh machine tests the locked stack."""
    for marker in ("<!-- main-command -->", "<!-- test-command -->"):
        assert "-c constraints.txt" in _command_after(marker), marker


def test_lock_pins_every_dependency_within_its_lower_bound():
    """constraints.txt pins each pyproject dependency (and the test extra) exactly, inside its range."""
    import tomllib

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    pinned = {}
    for line in (ROOT / "constraints.txt").read_text(encoding="utf-8").splitlines():
        if line and not line[0].isspace() and not line.startswith("#"):
            name, _, version = line.split(";")[0].strip().partition("==")
            assert version, f"constraints.txt line {line!r} is not an exact pin"
            pinned[canonicalize_name(name.split("[")[0])] = version
    for spec in [*project["dependencies"], *project["optional-dependencies"]["test"]]:
        req = Requirement(spec)
        name = canonicalize_name(req.name)
        assert name in pinned, f"{req.name} is not in constraints.txt: run bash .ci/update-lock"
        assert req.specifier.contains(pinned[name]), f"lock {name}=={pinned[name]} violates {spec}"

"""Regenerate the README gallery: run the main job and write its standard plots, small.

Usage: ``python docs/gallery/make_gallery.py [--scenario scenarios/goes8_detumble.toml]``.
The full run goes to a temporary folder; only the down-sampled PNGs land in ``docs/gallery/``.
"""

import argparse
import tempfile
from pathlib import Path

from spinevo.run.runner import run_scenario
from spinevo.view.plots import write_standard_plots

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent


def main(argv=None) -> list[Path]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "scenarios" / "goes8_detumble.toml"))
    parser.add_argument("--dpi", type=int, default=60, help="resolution of the committed PNGs")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        result = run_scenario(args.scenario, Path(tmp) / "run", progress=True, plots=False)
        paths = write_standard_plots(result.dataset, HERE, dpi=args.dpi)
    for p in paths:
        print(f"wrote {p.relative_to(ROOT)} ({p.stat().st_size // 1024} KiB)")
    return paths


if __name__ == "__main__":
    main()

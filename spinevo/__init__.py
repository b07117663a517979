"""spinevo: spin evolution of defunct satellites with structural (Bouc-Wen) dissipation feedback.

The package is layered (see ``README.md``): ``structure`` (beam FEM), ``hysteresis`` (Bouc-Wen),
``seed`` (the AMOS 2019 seed-paper pipeline), ``flexible`` (Exudyn model, the only place that
imports exudyn), ``rigid``/``evolve`` (long-horizon spin evolution).  Importing the top-level
package imports none of the heavy optional back ends.
"""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("spinevo")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]

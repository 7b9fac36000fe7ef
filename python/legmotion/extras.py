"""Optional parts of legmotion, installed as pip extras.

===========  ==============================  ============================================
extra        brings                          used by
===========  ==============================  ============================================
``sim``      MuJoCo                          ``legmotion simulate`` (docs/simulation.md)
``robots``   example-robot-data              robot configs with ``cmeel://`` URDFs (Talos)
``view``     meshcat, trimesh                ``legmotion view`` (3-D replay in the browser)
``sweep``    Ray, pyarrow                    ``legmotion sweep`` (Parquet tables, clusters)
===========  ==============================  ============================================

``require("sim", "mujoco")`` imports and returns the module, or raises :class:`MissingExtra`
whose one-line message names the extra to install; the command line prints it and exits 2.
"""
from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["MissingExtra", "require", "EXTRAS"]

EXTRAS = {
    "sim": "MuJoCo physics simulation",
    "robots": "the public robot models of example-robot-data",
    "view": "the 3-D replay in the browser",
    "sweep": "sweeps (Parquet tables, Ray clusters)",
}


class MissingExtra(ImportError):
    """An optional part is not installed; the message says which extra brings it."""

    def __init__(self, extra: str, module: str, what: str = ""):
        self.extra = extra
        self.module = module
        need = what or EXTRAS.get(extra, extra)
        super().__init__(f"{need} needs the '{extra}' extra (Python module '{module}' is not "
                         f"installed): pip install 'legmotion[{extra}]'")


def require(extra: str, module: str, what: str = "") -> ModuleType:
    """Imports ``module`` or raises MissingExtra naming ``extra``."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        if getattr(e, "name", module) not in (module, module.split(".")[0]):
            raise  # the module is there but one of its own imports failed: a real error
        raise MissingExtra(extra, module, what) from None


def require_distribution(extra: str, distribution: str, what: str = "") -> None:
    """Raises MissingExtra when the pip distribution (a data-only package) is not installed."""
    from importlib import metadata

    try:
        metadata.distribution(distribution)
    except metadata.PackageNotFoundError:
        raise MissingExtra(extra, distribution, what) from None

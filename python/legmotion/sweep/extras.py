"""The ``[sweep]`` extra (Ray, pyarrow): one line naming it when a module is missing."""
from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["require", "missing_extra"]


def missing_extra(module: str) -> ImportError:
    try:
        from legmotion.extras import MissingExtra
        return MissingExtra("sweep", module)
    except ImportError:
        return ImportError(f"sweeps need the 'sweep' extra (Python module '{module}' is not "
                           f"installed): pip install 'legmotion[sweep]'")


def require(module: str) -> ModuleType:
    try:
        return importlib.import_module(module)
    except ImportError as e:
        if getattr(e, "name", module) not in (module, module.split(".")[0]):
            raise
        raise missing_extra(module) from None

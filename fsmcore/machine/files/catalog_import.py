"""A sequence file's ``catalog``: the user's ``Catalog``, imported from the file's folder first, then the Python path.

``package.module:NAME`` names it. The top-level module or package is looked up
in the file's folder first and, when it is there, imported from there with
``importlib``'s own machinery; otherwise (or without a folder) it is imported
from the Python path as any import is. The Python path itself is never changed,
so the module's own imports resolve as any import does. A module already
imported is used as it is, and a module that fails to import leaves nothing
behind. Importing it runs the user's code, as importing any Python module does.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

from fsmcore.machine.catalog import Catalog


def import_catalog(reference: str, folder: Path | None = None) -> tuple[Catalog | None, str]:
    """The ``Catalog`` at ``"package.module:NAME"`` (imported from ``folder`` first), or None and why not."""
    module_name, _, attribute = reference.partition(":")
    if not module_name or not attribute:
        return None, f"{reference!r} must be 'package.module:NAME', naming a fsmcore.machine.Catalog"
    try:
        module = _import(module_name, folder)
    except SystemExit as error:  # sys.exit() in the user's module would end the command as if all were well
        return None, f"cannot import {module_name!r}: it called sys.exit({error.code!r}) while being imported"
    except Exception as error:  # the user's module: any failure to import it is reported, not raised
        return None, f"cannot import {module_name!r}: {type(error).__name__}: {error}"
    found = getattr(module, attribute, None)
    if not isinstance(found, Catalog):
        what = "nothing" if found is None else f"a {type(found).__name__}"
        return (
            None,
            f"{reference!r} is {what}; it must name a fsmcore.machine.Catalog (e.g. CATALOG.copy() extended)",
        )
    return found, ""


def _import(module_name: str, folder: Path | None) -> ModuleType:
    """``module_name``, its top-level module or package taken from ``folder`` when it is there and not imported."""
    top = module_name.partition(".")[0]
    if folder is not None and top not in sys.modules:
        spec = importlib.machinery.PathFinder.find_spec(top, [str(folder.resolve())])
        if spec is not None:
            module = importlib.util.module_from_spec(spec)
            # registered before it runs, as an import does: its own dataclasses and submodules look it up there
            sys.modules[top] = module
            try:
                if spec.loader is not None:  # None: a namespace package, which has no code of its own
                    spec.loader.exec_module(module)
            except BaseException:
                del sys.modules[top]
                raise
    return importlib.import_module(module_name)

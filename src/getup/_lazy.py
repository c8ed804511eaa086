"""Public names of a package loaded on first use (PEP 562), for the package's ``__init__``.

A room's ``__init__.py`` lists its public names and the module defining each; importing the
package imports none of them, so ``import getup.sim`` (and the command line's start-up, which
imports the rooms) loads no CasADi, NumPy or MuJoCo until a name is used. A public name
never equals a submodule's name (``tests/test_api.py`` holds it): importing the submodule
would replace the name on the package.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_names(package: str, api: Mapping[str, Sequence[str]]
               ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package`` for the public names ``api``.

    Parameters
    ----------
    package : str
        The package's name (its ``__name__``).
    api : mapping of str to sequence of str
        Each module of the package and the public names it defines.

    Returns
    -------
    tuple of callables
        ``__getattr__(name)``: the name loaded from its module (and kept on the package);
        an AttributeError for any other name (so that ``from package import submodule``
        imports the submodule). ``__dir__()``: the package's names and the public ones.
    """

    where = {name: module for module, names in api.items() for name in names}

    def __getattr__(name: str) -> Any:  # noqa: N807 (the module's own, PEP 562)
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(where[name]), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:  # noqa: N807
        return sorted(set(vars(sys.modules[package])) | set(where))

    return __getattr__, __dir__

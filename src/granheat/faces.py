"""Lazy package faces: a package's public names, imported on first use.

``granheat.mpr``, ``granheat.hx`` and ``granheat.study`` name what users need in ``__all__``
without importing scipy or matplotlib when the package is imported (``granheat --help`` and
``granheat mpr fit`` import these packages; tests/test_startup.py holds their cost):
:func:`lazy_face` gives the package a module-level ``__getattr__`` (PEP 562) that imports a
name's module when the name is first asked for.
"""

from importlib import import_module


def lazy_face(package: str, names: dict[str, tuple[str, ...]]):
    """``(__getattr__, __dir__, __all__)`` for ``package`` whose public names are
    ``names`` ({submodule: (name, ...)}); a name resolves to the submodule's attribute."""
    home = {name: module for module, listed in names.items() for name in listed}

    def __getattr__(name: str):
        if name not in home:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f"{package}.{home[name]}"), name)
        setattr(import_module(package), name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(import_module(package))) | set(home))

    return __getattr__, __dir__, sorted(home)

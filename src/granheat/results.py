"""The one face of granheat's results and of the objects that compute them.

A result (a fit, a k_eff, a rating, a profile) is a frozen dataclass with

* ``to_dict()``: JSON-ready data (SI values; arrays as lists, nested dataclasses as dicts);
* ``from_dict(data)`` (classmethod): the result again, from what ``to_dict`` gave;
* ``write_json(path)``: ``to_dict`` written atomically (:func:`granheat.outputs.write_json`);
* ``read_json(path)`` (classmethod): ``from_dict`` of such a file;
* ``report()``: a short text report; ``table()``: its numbers as a list of rows (dicts);

and figures come from functions ``plot_*(result, ax=None)`` that return the axes.
:class:`Result` gives ``to_dict``, ``from_dict``, ``write_json`` and ``read_json`` from the
dataclass fields and their type hints; a result with more to say overrides ``to_dict`` and
``from_dict``.

A compute object (freud style) is configured in its constructor, ``compute(...)`` (``run``
for analyses over frames) returns itself, and :attr:`Computation.result` raises
:class:`~granheat.errors.NotRunError` before.
"""

import dataclasses
import json
import types
import typing
from pathlib import Path

from granheat.errors import DataError, NotRunError


def to_data(value):
    """``value`` as JSON-ready data: dataclasses as dicts of their fields, numpy arrays and
    tuples as lists, numpy scalars as Python numbers, complex arrays as
    ``{"real": [...], "imag": [...]}``, paths as strings.

    Parameters
    ----------
    value : object
        The value.

    Returns
    -------
    object
        Its JSON-ready form.
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_data(getattr(value, f.name)) for f in dataclasses.fields(value)
                if f.init and f.compare}
    if getattr(value, "dtype", None) is not None and value.dtype.kind == "c":
        return {"real": value.real.tolist(), "imag": value.imag.tolist()}
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [to_data(v) for v in value]
    if isinstance(value, dict):
        return {str(k): to_data(v) for k, v in value.items()}
    if isinstance(value, Path):
        return str(value)
    return value


def from_data(hint, data):
    """``data`` (from :func:`to_data`) as the type ``hint``: dataclasses from dicts of their
    fields, numpy arrays, tuples and paths from their JSON forms, dicts entry by entry;
    other values as they are.

    Parameters
    ----------
    hint : type
        The type (a type hint) to rebuild.
    data : object
        The JSON-ready data.

    Returns
    -------
    object
        The value.
    """
    import numpy as np

    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        if data is None:
            return None
        return from_data(next(a for a in typing.get_args(hint) if a is not type(None)), data)
    if dataclasses.is_dataclass(hint):
        hints = typing.get_type_hints(hint)
        return hint(**{f.name: from_data(hints[f.name], data[f.name])
                       for f in dataclasses.fields(hint)
                       if f.init and f.compare and f.name in data})
    if hint is Path:
        return Path(data)
    if origin is dict and typing.get_args(hint):
        return {k: from_data(typing.get_args(hint)[1], v) for k, v in data.items()}
    if hint is np.ndarray:
        if isinstance(data, dict):
            return np.asarray(data["real"], float) + 1j * np.asarray(data["imag"], float)
        return np.asarray(data, dtype=float if not data else None)
    if origin is tuple or hint is tuple:
        args = typing.get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(from_data(args[0], v) for v in data)
        if args:
            return tuple(from_data(a, v) for a, v in zip(args, data, strict=True))
        return tuple(data)
    if hint is float:
        return float(data)
    return data


def rows_of(columns: dict) -> list[dict]:
    """Equal-length columns as rows, the form of a result's ``table()``; numpy values become
    Python numbers.

    Parameters
    ----------
    columns : dict
        {name: array or list}, all of one length.

    Returns
    -------
    list of dict
        One {name: value} per row.
    """
    lists = {k: v.tolist() if hasattr(v, "tolist") else list(v) for k, v in columns.items()}
    return [dict(zip(lists, row, strict=True)) for row in zip(*lists.values(), strict=True)]


class Result:
    """The JSON face of a result dataclass (see the module docstring)."""

    def to_dict(self) -> dict:
        """The result as JSON-ready data (SI values)."""
        return to_data(self)

    @classmethod
    def from_dict(cls, data: dict, where: str = "result"):
        """The result that :meth:`to_dict` gave (``where`` names it in errors)."""
        try:
            return from_data(cls, data)
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise DataError(f"{where}: not a granheat {cls.__name__} ({type(exc).__name__}: "
                            f"{exc})") from exc

    def write_json(self, path) -> Path:
        """Write :meth:`to_dict` to ``path`` atomically.

        Parameters
        ----------
        path : str or path-like
            The JSON file.

        Returns
        -------
        pathlib.Path
            The path written.
        """
        from granheat.outputs import write_json

        return write_json(path, self.to_dict())

    @classmethod
    def read_json(cls, path):
        """The result in a file that :meth:`write_json` wrote."""
        from granheat.inputs import read_text

        try:
            data = json.loads(read_text(path))
        except json.JSONDecodeError as exc:
            raise DataError(f"{path}: not JSON ({exc})") from exc
        if not isinstance(data, dict):
            raise DataError(f"{path}: not a granheat {cls.__name__}")
        return cls.from_dict(data, str(path))


class Computation:
    """The guard of a compute object: :attr:`result` raises
    :class:`~granheat.errors.NotRunError` until the object has computed one. A subclass names
    its computing call in ``compute_call`` and stores what it computed in ``_result`` (other
    outputs through ``_computed``)."""

    compute_call: str  # the call that computes, as the guard's message names it
    _result = None

    @property
    def result(self):
        """What the last computation gave; raises :class:`~granheat.errors.NotRunError` before."""
        return self._computed(self._result)

    def _computed(self, value):
        if value is None:
            raise NotRunError(f"{type(self).__name__}: no result yet; call "
                              f"{self.compute_call} first")
        return value

"""Reading input files through one gate: every reader gets a whole, readable, UTF-8 text.

:func:`read_text` serves every text reader (TOML case, recipe, design, study, material and
campaign files; sweep, detector, lock-in and packing CSVs; JSON state),
:func:`readable_file` the readers of binary formats (HDF5, .npz) and of files too large to
read at once (dumps), and :func:`decode_line` the text those stream; :func:`read_sidecar`
reads the JSON metadata beside a CSV file granheat wrote. A missing file, a folder, a file
that cannot be read, a file that is not UTF-8 text or holds NUL bytes (a binary file) raises
the reader's error class (:class:`~granheat.errors.ConfigError` for configuration, the
default :class:`~granheat.errors.DataError` for data) with one line naming the file.
"""

from pathlib import Path

from granheat.errors import DataError


def readable_file(path, error=DataError) -> Path:
    """``path`` as a :class:`~pathlib.Path` once it is known to be a regular file this process can
    open; raises ``error`` naming the file otherwise."""
    path = Path(path)
    try:
        if not path.exists():
            raise error(f"{path}: no such file")
        if path.is_dir():
            raise error(f"{path}: is a folder, expected a file")
        with path.open("rb"):
            pass
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from exc
    return path


def decode_line(raw: bytes, path, lineno: int, error=DataError) -> str:
    """One line of a text file streamed as bytes, decoded as UTF-8 (``lineno`` counts from
    1, for the message)."""
    if b"\0" in raw:
        raise error(f"{path}: line {lineno}: a binary file, not text (NUL byte)")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: line {lineno}: not UTF-8 text (byte 0x{raw[exc.start]:02x})") \
            from exc


def read_text(path, error=DataError) -> str:
    """The whole of text file ``path`` as a string (UTF-8, an initial byte-order mark
    dropped); raises ``error`` naming the file if it is missing, a folder, unreadable,
    binary or not UTF-8."""
    path = readable_file(path, error)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from exc
    if b"\0" in data:
        raise error(f"{path}: a binary file, not text (NUL byte at offset {data.index(0)})")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise error(f"{path}: line {line}: not UTF-8 text (byte 0x{data[exc.start]:02x})") \
            from exc


def read_sidecar(path, kind: str, error=DataError) -> dict | None:
    """The metadata of CSV file ``path`` from its sidecar ``NAME.csv.json``
    (:func:`granheat.outputs.sidecar_path`, written by :func:`granheat.outputs.write_csv`)
    without its ``format`` key, or None when there is no sidecar. A sidecar that cannot be
    read, is not JSON, is not an object or is not of format ``kind`` raises ``error`` in one
    line naming it."""
    import json

    from granheat.outputs import sidecar_path

    sidecar = sidecar_path(path)
    if not sidecar.exists():
        return None
    try:
        data = json.loads(read_text(sidecar, error))
    except json.JSONDecodeError as exc:
        raise error(f"{sidecar}: not valid JSON (line {exc.lineno}: {exc.msg})") from exc
    if not isinstance(data, dict):
        raise error(f"{sidecar}: expected a JSON object of metadata")
    found = data.pop("format", None)
    if found != kind:
        raise error(f"{sidecar}: format {found!r}, expected {kind!r} (the sidecar of "
                    f"another file?)")
    return data


def sha256(path, error=DataError) -> str:
    """The SHA-256 hash (hex) of file ``path``'s bytes, to trace a result to its inputs."""
    import hashlib

    path = readable_file(path, error)
    digest = hashlib.sha256()
    try:
        with path.open("rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from exc
    return digest.hexdigest()

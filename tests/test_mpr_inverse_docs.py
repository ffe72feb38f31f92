"""The examples in docs/mpr-inverse.md run (examples are tests)."""

import contextlib
import io
import re
import shlex
from pathlib import Path

from granheat.cli import main

DOC = Path(__file__).resolve().parents[1] / "docs" / "mpr-inverse.md"


def blocks(kind):
    return re.findall(rf"```{kind}\n(.*?)```", DOC.read_text(), flags=re.S)


def test_documented_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    python = blocks("python")
    assert python
    for code in python:
        exec(compile(code, str(DOC), "exec"), {})
    commands = [line[2:] for block in blocks("console") for line in block.splitlines()
                if line.startswith("$ granheat ")]
    assert len(commands) == 3
    for command in commands:
        argv = shlex.split(command)[1:]
        target = None
        if ">" in argv:
            argv, target = argv[:argv.index(">")], argv[argv.index(">") + 1]
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            try:
                main(argv)
            except SystemExit as exc:
                assert exc.code in (0, None), command
        if target:
            Path(target).write_text(out.getvalue())
    assert Path("result.json").exists() and Path("fit.png").exists()
    assert Path("s9.png").exists()


def test_documented_sweep_sidecar_is_what_write_sweep_writes(tmp_path):
    """The sidecar docs/mpr-inverse.md shows is the one write_sweep writes for its metadata,
    and the header block it shows reads to the same metadata."""
    import json

    import numpy as np

    from granheat.mpr.sweep_data import SweepMetadata, read_sweep, sweep_from_phasor, write_sweep

    (shown,) = [json.loads(b) for b in blocks("json") if "granheat-sweep" in b]
    meta = SweepMetadata("hsp-40-70", 573.15, 0.01, 1)
    path = write_sweep(tmp_path / "s.csv", sweep_from_phasor([0.1], np.array([1.0 + 0j]),
                                                             metadata=meta))
    assert json.loads((tmp_path / "s.csv.json").read_text()) == shown
    (hand,) = [b for b in blocks("text") if "# material" in b]
    (tmp_path / "hand.csv").write_text(hand)
    assert read_sweep(tmp_path / "hand.csv").metadata == read_sweep(path).metadata

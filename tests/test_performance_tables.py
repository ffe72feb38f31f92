"""benchmarks/performance_tables.py: the writer of docs/performance.md's measured blocks."""

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _module():
    spec = importlib.util.spec_from_file_location("performance_tables",
                                                  ROOT / "benchmarks" / "performance_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_table_replaces_only_its_own_block_and_carries_its_conditions():
    pt = _module()
    table = pt.Table("demo", ("what", "time"), (pt.Row.now("sweep", "1.0 ms"),))
    text = ("a\n<!-- table: demo -->\nold\n<!-- /table -->\n"
            "b\n<!-- table: other -->\nx\n<!-- /table -->\n")
    new = pt._replace(text, "table", "demo", table.markdown())
    assert "old" not in new and new.count("x\n") == 1
    row = new.splitlines()[4]
    assert re.match(r"\| sweep \| 1\.0 ms \| \d{4}-\d\d-\d\d \d\d:\d\d \| \d+\.\d \| .+cores", row)


def test_missing_markers_are_an_error_not_a_silent_skip():
    pt = _module()
    with pytest.raises(ValueError, match="no <!-- output: bench_x -->"):
        pt._replace("nothing here", "output", "bench_x", "body")


def test_every_benchmark_has_its_markers_in_the_document():
    pt = _module()
    text = (ROOT / "docs" / "performance.md").read_text()
    for name in pt.BENCHMARKS:
        path = ROOT / "benchmarks" / f"{name}.py"
        source = path.read_text()
        if "def tables(" in source:
            keys = re.findall(r'Table\("(\w+)"', source)
            assert keys, name
            for key in keys:
                assert f"<!-- table: {key} -->" in text, key
        else:
            assert f"<!-- output: {name} -->" in text, name

"""Progress when stderr is no terminal: complete lines with done/total, elapsed and an ETA
at the job's own rate; silent under --quiet. And the root command's verbosity options."""

import io
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from granheat import progress as progress_module
from granheat.progress import PlainProgress, clock, progress

ROOT = Path(__file__).resolve().parents[1]
LINE = re.compile(r"^(?P<what>[^:]+): (?P<done>\d+)/(?P<total>\d+) \((?P<pct>\d+) %\)"
                  r"(, [^,]+)*, elapsed (\d+:\d\d:\d\d), ETA (?P<eta>\d+:\d\d:\d\d|-:--:--)$")


class Clock:
    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


@pytest.fixture
def fake_clock(monkeypatch):
    """A clock the test moves; a display's lines from a task's start (the first-line delay
    has its own test)."""
    now = Clock()
    monkeypatch.setattr(progress_module.time, "monotonic", now)
    monkeypatch.setattr(progress_module, "FIRST_LINE_SECONDS", 0.0)
    return now


def test_clock():
    assert clock(0) == "0:00:00" and clock(3725.4) == "1:02:05"
    assert clock(float("inf")) == "-:--:--" and clock(-1) == "-:--:--"


def test_lines_at_each_tenth_with_the_eta_at_the_jobs_own_rate(fake_clock):
    out = io.StringIO()
    bar = PlainProgress(stream=out)
    task = bar.add_task("fitting", total=20)
    for _ in range(20):
        fake_clock.now += 2.0  # 2 s per item
        bar.advance(task)
    lines = out.getvalue().splitlines()
    assert len(lines) == 11  # the start and each tenth, the last being the completion
    assert all(LINE.match(line) for line in lines), lines
    assert lines[0] == "fitting: 0/20 (0 %), elapsed 0:00:00, ETA -:--:--"
    assert lines[5] == "fitting: 10/20 (50 %), elapsed 0:00:20, ETA 0:00:20"
    assert lines[-1] == "fitting: 20/20 (100 %), elapsed 0:00:40, ETA 0:00:00"


def test_a_resumed_count_measures_its_rate_from_where_it_resumed(fake_clock):
    """A DEM run resumed at step 50 000 of 100 000: the steps done before are not work of
    this session, so the rate is measured from the first count."""
    out = io.StringIO()
    bar = PlainProgress(("t = {task.fields[simtime]} s", "{task.fields[rate]}"), stream=out)
    task = bar.add_task("transient", total=2_000_000, simtime="0", rate="")
    bar.update(task, completed=1_000_000, simtime="0.5", rate="")
    fake_clock.now += 100.0
    bar.update(task, completed=1_200_000, simtime="0.6", rate="2000 steps/s")
    last = out.getvalue().splitlines()[-1]
    assert last == ("transient: 1200000/2000000 (60 %), t = 0.6 s, 2000 steps/s, "
                    "elapsed 0:01:40, ETA 0:06:40")


def test_a_quick_job_or_one_refused_at_once_leaves_no_line(fake_clock, monkeypatch):
    """No line in a task's first 2 s: a job done (or stopped by a bad input) by then
    writes none, and one that runs on writes its first line at its first count after."""
    monkeypatch.setattr(progress_module, "FIRST_LINE_SECONDS", 2.0)
    out = io.StringIO()
    with PlainProgress(stream=out) as bar:
        quick = bar.add_task("analysing run", total=1, completed=1)
        fake_clock.now += 0.5
        bar.advance(quick, 0)
    assert out.getvalue() == ""
    with PlainProgress(stream=out) as bar:
        slow = bar.add_task("settling", total=100)
        fake_clock.now += 1.0
        bar.advance(slow)
        assert out.getvalue() == ""
        fake_clock.now += 1.5
        bar.advance(slow)
    assert out.getvalue() == "settling: 2/100 (2 %), elapsed 0:00:02, ETA 0:02:02\n"


def test_a_slow_job_writes_a_line_a_minute_between_tenths(fake_clock):
    out = io.StringIO()
    bar = PlainProgress(stream=out)
    task = bar.add_task("settle", total=1000)
    for _ in range(5):
        fake_clock.now += progress_module.LINE_SECONDS
        bar.advance(task)
    assert len(out.getvalue().splitlines()) == 1 + 5


def test_an_unknown_total_and_printed_text(fake_clock):
    out = io.StringIO()
    with PlainProgress(stream=out) as bar:
        task = bar.add_task("cases")
        bar.console.print("a case finished")
        bar.update(task, completed=3, total=4)
        bar.remove_task(task)
        bar.advance(task)  # (a removed task is ignored)
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("cases: 0, elapsed") and lines[1] == "a case finished"
    assert lines[2].startswith("cases: 3/4 (75 %)")


def test_quiet_and_disabled_displays_write_nothing(capsys):
    for quiet, enabled in ((True, True), (False, False)):
        progress_module.set_quiet(quiet)
        try:
            with progress(enabled=enabled) as bar:
                bar.advance(bar.add_task("x", total=2), 2)
        finally:
            progress_module.set_quiet(False)
    assert capsys.readouterr().err == ""
    assert progress_module.shown() and not progress_module.shown(False)


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    from granheat.packing import write_packing
    from granheat.testing import simple_cubic

    return write_packing(tmp_path_factory.mktemp("pack") / "sc.npz",
                         simple_cubic(3, 0.5e-3, overlap=1e-6))


def _granheat(*argv, stderr_file: Path):
    """``granheat ARGV`` in a new process, stderr into ``stderr_file``, its display's lines
    from each task's start (so that a job of a second shows them)."""
    code = ("import sys; import granheat.progress as p; p.FIRST_LINE_SECONDS = 0.0; "
            "from granheat.cli import main; main(sys.argv[1:])")
    with open(stderr_file, "w") as err:
        proc = subprocess.run([sys.executable, "-c", code, *map(str, argv)],
                              stdout=subprocess.PIPE, stderr=err, text=True, cwd=ROOT,
                              env=dict(os.environ, PYTHONPATH=str(ROOT / "src")))
    return proc.returncode, proc.stdout, stderr_file.read_text()


def test_progress_in_a_log_file_is_complete_lines_with_an_eta(packing, tmp_path):
    """``granheat keff`` with stderr in a file (nohup, CI): its k_eff(T) progress comes as
    plain lines, each whole, with done/total and an ETA; the result is on stdout."""
    code, out, err = _granheat("keff", packing, "-T", "300degC,400degC,500degC",
                               stderr_file=tmp_path / "log.txt")
    assert code == 0 and out.strip(), err
    lines = err.splitlines()
    assert lines and all(LINE.match(line) for line in lines), err
    assert lines[-1].startswith("k_eff vs T: 3/3 (100 %)") and "ETA 0:00:00" in lines[-1]
    assert "\r" not in err and "\x1b" not in err  # no terminal control in a file


def test_quiet_silences_progress_and_verbose_shows_debug(packing, tmp_path):
    code, out_quiet, err = _granheat("--quiet", "keff", packing, "-T", "300degC",
                                     stderr_file=tmp_path / "q.txt")
    assert code == 0 and err == ""
    code, out_verbose, err = _granheat("--verbose", "keff", packing, "-T", "300degC",
                                       stderr_file=tmp_path / "v.txt")
    assert code == 0 and out_verbose == out_quiet
    assert re.search(r"^granheat: debug: granheat\.cli: ", err, re.M), err


@pytest.mark.parametrize("argv", [["--quiet", "--verbose"], ["--log-level", "loud"],
                                  ["--quiet", "--log-level", "info"]])
def test_verbosity_options_that_contradict_are_one_line_and_exit_2(argv, capsys):
    from granheat.cli import main

    with pytest.raises(SystemExit) as exc:
        main([*argv, "materials"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granheat: error: ")


def test_log_records_of_the_library_reach_the_commands_handler(capsys):
    """The library logs to ``granheat.*`` loggers; the command's one handler writes them
    as ``granheat: ...`` lines, warnings marked, and is taken back when main returns."""
    import logging

    from granheat.cli import LOG_LEVELS, configure_logging, main

    configure_logging(LOG_LEVELS["info"])
    logging.getLogger("granheat.mpr.fit").warning("a note")
    logging.getLogger("granheat.dem.run").debug("not shown")
    logging.getLogger("granheat.study").info("step done")
    main(["materials"])  # (and main leaves logging as it found it)
    err = capsys.readouterr().err.splitlines()
    assert err == ["granheat: warning: a note", "granheat: step done"]
    assert not logging.getLogger("granheat").handlers


def test_a_phase_that_ends_short_of_its_total_gets_its_last_line(fake_clock):
    """A DEM bed that settles before its step limit: its last count is written when the
    next phase starts, and a task still open when the display closes likewise."""
    out = io.StringIO()
    with PlainProgress(stream=out) as bar:
        settle = bar.add_task("settling", total=1000)
        fake_clock.now += 5.0
        bar.update(settle, completed=42)
        sample = bar.add_task("sampling", total=10)
        bar.update(sample, completed=3)
        bar.remove_task(settle)
        assert bar.add_task("again") != sample  # (ids are never reused)
    lines = out.getvalue().splitlines()
    assert lines[1].startswith("settling: 42/1000 (4 %), elapsed 0:00:05, ETA ")
    assert sum(line.startswith("sampling: 3/10") for line in lines) == 1

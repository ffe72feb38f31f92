"""The command-line help reads as prose: one summary line per command, paragraphs reflowed."""

import typer

from granheat.cli import _reflow, _reflowed, app


def _commands(command, path=()):
    subs = getattr(command, "commands", None)
    if not subs:
        yield " ".join(path), command
    for name, sub in (subs or {}).items():
        yield from _commands(sub, (*path, name))


def test_reflow_joins_prose_lines_and_keeps_lists():
    text = "First line\n    goes on.\n\n    - one\n    - two\n\n    Last\n    paragraph."
    assert _reflow(text) == "First line goes on.\n\n- one\n- two\n\nLast paragraph."
    assert _reflow(None) is None


def test_every_command_has_a_short_summary_and_no_ragged_help():
    # the command list shows each first paragraph: a summary that fits the listing (the
    # rich table gives it about 60 characters per line; two lines at most)
    root = _reflowed(typer.main.get_command(app))
    for name, command in _commands(root):
        first = (command.help or "").split("\n\n")[0]
        assert first, f"{name}: no help"
        assert len(first) <= 120, f"{name}: summary of {len(first)} characters: {first!r}"
        for part in command.help.split("\n\n"):
            lines = part.splitlines()
            assert len(lines) == 1 or all(line.lstrip()[:1] in "-*0123456789"
                                          for line in lines), f"{name}: ragged {part!r}"

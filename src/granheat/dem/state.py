"""Reading a run folder's state.json: the checkpointed progress of a DEM run.

:func:`read_state` checks what a resume, a fork and ``granheat dem status`` rely on (a JSON
object with a known phase, non-negative step and frame counts, a restart file that is in the
folder) so that a corrupt or hand-edited state gives one line naming the file, not a
traceback inside the run.
"""

import json
from pathlib import Path

from granheat.errors import ConfigError
from granheat.inputs import read_text

PHASES = ("settle", "transient", "stop", "sample", "done")


def read_state(path) -> dict:
    """The state in ``path`` (a run folder's state.json), checked; :class:`ConfigError`
    naming the file and key otherwise."""
    path = Path(path)
    try:
        state = json.loads(read_text(path, ConfigError))
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    if not isinstance(state, dict):
        raise ConfigError(f"{path}: expected a JSON object")
    for key in ("phase", "step", "frames"):
        if key not in state:
            raise ConfigError(f"{path}: missing key {key!r}")
    if state["phase"] not in PHASES:
        raise ConfigError(f"{path}: phase: expected one of {', '.join(PHASES)}, got "
                          f"{state['phase']!r}")
    for key in ("step", "frames"):
        value = state[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError(f"{path}: {key}: expected an integer >= 0, got {value!r}")
    restart = state.get("restart")
    if restart is not None:
        if not isinstance(restart, str) or Path(restart).name != restart or not restart:
            raise ConfigError(f"{path}: restart: expected a file name in the run folder, got "
                              f"{restart!r}")
        if not (path.parent / restart).is_file():
            raise ConfigError(f"{path}: restart: {restart} is not in {path.parent}")
    blocks = state.get("blocks", [])
    if not isinstance(blocks, list):
        raise ConfigError(f"{path}: blocks: expected a list")
    return state

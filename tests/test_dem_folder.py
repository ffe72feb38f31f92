"""A DEM run folder's state.json as a RunState: the round trip, the format runs have
written, and the one-line messages of a state a run cannot go on from."""

import json

import pytest

from granheat.dem.folder import RECIPE, STATE, RunState, restart_name, run_state
from granheat.errors import ConfigError

#: the state.json of a conveyor channel sampling, as runs write it (indent 1)
SAMPLING = {
    "phase": "sample", "step": 120000, "frames": 4,
    "restart": "checkpoint-0000120000.restart", "interval": 37, "solid_fraction": 0.5931,
    "surface": 0.0412, "blocks": [
        {"step": 90000, "velocity": 0.0049, "snapshot_velocity": 0.0051,
         "solid_fraction": 0.5902}],
    "frame_velocity": [[110000, 0.00502, 0.5911], [120000, 0.00497, 0.5915]],
    "flow_start_step": 60000, "conveyor_speed": 0.00531, "steady_step": 100000,
    "wall_seconds": 812.5, "wall_steps": 120000, "recent_steps_per_second": 151.2,
    "load_imbalance": {"step": 120000, "after": 1.02, "before": 1.31}}

#: a flow-periodic channel in its transient, forked from nothing
PERIODIC = {
    "phase": "transient", "step": 5000, "frames": 0,
    "restart": "checkpoint-0000005000.restart", "interval": None, "solid_fraction": 0.6,
    "surface": 0.02, "blocks": [
        {"step": 5000, "velocity": 0.011, "snapshot_velocity": 0.012, "solid_fraction": 0.6,
         "drive_base": 9.81, "carried": 9.5, "stress_target": 40.0,
         "period": [0.001, 0.009]}],
    "frame_velocity": [], "flow_start_step": 4000, "period": [0.001, 0.009],
    "particles": 812, "drive_base": 9.7, "seam_deleted": 3, "stress_target": 41.5,
    "carried": 9.5, "wall_seconds": 20.0, "wall_steps": 5000,
    "recent_steps_per_second": 250.0}


@pytest.mark.parametrize("data", [SAMPLING, PERIODIC], ids=["sampling", "periodic"])
def test_a_state_json_of_todays_format_reads_and_writes_back_the_same(tmp_path, data):
    (tmp_path / data["restart"]).write_bytes(b"restart")
    path = tmp_path / STATE
    path.write_text(json.dumps(data, indent=1))
    state = RunState.read(path)
    assert state.phase == data["phase"] and state.step == data["step"]
    assert state.blocks == data["blocks"] and state.extra == {}
    assert state.to_dict() == data
    state.write(tmp_path / "again.json")
    assert json.loads((tmp_path / "again.json").read_text()) == data
    assert RunState.read(tmp_path / "again.json") == state


def test_write_then_read_gives_the_same_state(tmp_path):
    state = RunState(phase="stop", step=7, frames=0, restart=restart_name(7), surface=0.03,
                     blocks=[{"step": 7, "velocity": 0.005}], stopped_step=7,
                     forked_from={"run": "/runs/flow", "step": 7}, extra={"note": "by hand"})
    (tmp_path / state.restart).write_bytes(b"restart")
    state.write(tmp_path / STATE)
    assert RunState.read(tmp_path / STATE) == state
    assert RunState.from_dict(state.to_dict()) == state


def test_a_new_run_writes_the_keys_it_starts_with_and_the_others_once_set():
    assert RunState().to_dict() == {
        "phase": "settle", "step": 0, "frames": 0, "restart": None, "interval": None,
        "solid_fraction": None, "surface": None, "blocks": [], "frame_velocity": [],
        "flow_start_step": None, "wall_seconds": 0.0, "wall_steps": 0}
    assert RunState(conveyor_speed=0.005).to_dict()["conveyor_speed"] == 0.005


def test_unknown_keys_are_kept():
    state = RunState.from_dict({"phase": "done", "step": 3, "frames": 1, "comment": "x"})
    assert state.extra == {"comment": "x"} and state.to_dict()["comment"] == "x"


def test_restart_name_has_ten_digits():
    assert restart_name(42) == "checkpoint-0000000042.restart"


@pytest.mark.parametrize("text, message", [
    ("{", "not valid JSON"),
    ("[]", "expected a JSON object"),
    ('{"phase": "settle", "step": 0}', "missing key 'frames'"),
    ('{"phase": "flying", "step": 0, "frames": 0}', "phase: expected one of settle, "),
    ('{"phase": "settle", "step": -1, "frames": 0}', "step: expected an integer >= 0"),
    ('{"phase": "settle", "step": 0, "frames": true}', "frames: expected an integer >= 0"),
    ('{"phase": "settle", "step": 0, "frames": 0, "restart": "../../etc/x"}',
     "restart: expected a file name in the run folder"),
    ('{"phase": "settle", "step": 0, "frames": 0, "restart": "gone.restart"}',
     "restart: gone.restart is not in"),
    ('{"phase": "settle", "step": 0, "frames": 0, "blocks": {}}', "blocks: expected a list"),
])
def test_a_state_a_run_cannot_go_on_from_is_one_line_naming_file_and_key(tmp_path, text,
                                                                         message):
    path = tmp_path / STATE
    path.write_text(text)
    with pytest.raises(ConfigError) as caught:
        RunState.read(path)
    assert str(caught.value).startswith(f"{path}: ") and message in str(caught.value)
    assert "\n" not in str(caught.value)


def test_run_state_of_a_folder(tmp_path):
    with pytest.raises(ConfigError, match="not a DEM run folder"):
        run_state(tmp_path)
    (tmp_path / RECIPE).write_text("")
    assert run_state(tmp_path) == RunState()
    (tmp_path / STATE).write_text('{"phase": "done", "step": 9, "frames": 2}')
    assert run_state(tmp_path).step == 9

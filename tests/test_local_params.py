"""The local planner's parameters: one YAML file of names, units and defaults, read back strictly."""

import pytest

from ibjps.local import DEFAULT_PARAMS_FILE, DWAParams, FourWheelDiffDrive, load_config

# That the shipped defaults file is generated from the declarations, with unit, range and meaning of every
# parameter, is checked with the rest of the parameter table in test_params_table.py.


def test_loading_the_defaults_file_gives_the_defaults():
    assert load_config(DEFAULT_PARAMS_FILE) == (FourWheelDiffDrive(), DWAParams())
    assert load_config(None) == (FourWheelDiffDrive(), DWAParams())


def test_a_subset_overrides_only_what_it_names(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("max_vel_x: 1.2\npath_weight: 0\nrobot:\n  robot_radius: 0.3\n")
    robot, params = load_config(f)
    assert robot.max_vel_x == 1.2 and robot.robot_radius == 0.3 and params.path_weight == 0
    assert params.sim_time == DWAParams().sim_time


def test_samples_are_at_least_a_thousand_by_default():
    p = DWAParams()
    assert p.vx_samples * p.vth_samples >= 1000


@pytest.mark.parametrize("text, words", [
    ("max_vel: 1\n", "unknown parameter(s) max_vel"),
    ("sim_time: -1\n", "sim_time must be positive"),
    ("vx_samples: 2.5\n", "integer"),
    ("global_planner: nope\n", "global_planner must be one of"),
    ("- a\n- b\n", "expected a mapping"),
    ("max_vel_x: [1\n", "not valid YAML"),
])
def test_bad_files_say_which_file_and_what(tmp_path, text, words):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ValueError) as err:
        load_config(f)
    assert str(f) in str(err.value) and words in str(err.value)


def test_the_ros_docs_name_only_real_parameters():
    # docs/ros.md quotes no defaults (docs/parameters.md is generated for that); the names it points
    # move_base users to must exist
    import re
    from pathlib import Path

    from ibjps.ros.node import ros_parameter_table

    text = (Path(__file__).resolve().parents[1] / "docs" / "ros.md").read_text(encoding="utf-8")
    section = text[text.index("### Parameters"):text.index("### Launch")]
    tail = section[section.index("The ones move_base users look for first"):]
    names = set(re.findall(r"`([a-z_]+)`", tail))
    known = {spec.name for spec in ros_parameter_table()}
    assert len(names) >= 20
    assert names <= known, sorted(names - known)

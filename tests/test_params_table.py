"""The parameter table: every parameter of the robot, the DWA and the ROS node declared once (name, type, unit,
default, range, meaning), and what is generated from it: the checks, the defaults file, the docs page, the CLI
help and the ROS 2 parameter descriptors. The checks below run over the table, so a new parameter is covered
as soon as it is declared."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from clihelp import run
from ibjps.cli import params_cmd
from ibjps.cli.params_cmd import DOCS_PAGE, parameters_markdown
from ibjps.local import params as local_params
from ibjps.local.params import (
    DEFAULT_PARAMS_FILE,
    DWAParams,
    config_from_dict,
    default_params_yaml,
    load_config,
    parameter_table,
)
from ibjps.local.paramspec import KINDS, param, specs
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.ros.node import (
    ROS_GROUP_TITLES,
    NodeParams,
    node_parameter_table,
    ros2_parameter_descriptors,
    ros_parameter_table,
    split_params,
)

ROOT = Path(__file__).resolve().parents[1]
CLASSES = {"robot": FourWheelDiffDrive, "dwa": DWAParams, "node": NodeParams}
TABLE = ros_parameter_table()
RANGED = [s for s in TABLE if s.has_range]
BY_NAME = {s.name: s for s in TABLE}


def _construct(spec, value):
    """The parameter class of ``spec`` with ``value`` for it (defaults for the rest)."""
    return CLASSES[spec.group](**{spec.name: value})


# ----------------------------------------------------------------------------- one row per field
def test_every_field_of_the_three_classes_has_one_row_with_unit_and_meaning():
    assert [s.group for s in TABLE] == sorted((s.group for s in TABLE), key=list(CLASSES).index)
    assert len(BY_NAME) == len(TABLE), "a name in two groups: the YAML file and the ROS node take one flat namespace"
    assert parameter_table() + node_parameter_table() == TABLE
    for group, cls in CLASSES.items():
        rows = [s for s in TABLE if s.group == group]
        default = cls()
        assert [s.name for s in rows] == [f.name for f in dataclasses.fields(cls)], group
        for spec, f in zip(rows, dataclasses.fields(cls), strict=True):
            assert spec.owner == cls.__name__ and spec.type == f.type and spec.type in KINDS
            assert spec.default == f.default == getattr(default, f.name), spec.name
            assert spec.description.strip() and len(spec.description) > 20, spec.name
            assert isinstance(spec.unit, str)
            if spec.kind.number:
                assert spec.unit, f"{spec.name}: a number needs a unit ('1' for a count, weight or ratio)"
            assert spec.accepts(spec.default), spec.name


def test_the_ranges_are_todays_checks():
    # spot checks of the encoding (the table is the documentation: these are the rules users read)
    assert BY_NAME["sim_time"].range_text() == "> 0"
    assert BY_NAME["vx_samples"].range_text() == ">= 2"
    assert BY_NAME["ramp_vx_samples"].range_text() == "0 or >= 2"
    assert BY_NAME["path_weight"].range_text() == ">= 0"
    assert BY_NAME["escape_vel"].range_text() == "< 0"
    assert BY_NAME["min_vel_x"].range_text() == "<= max_vel_x"
    assert BY_NAME["free_thresh"].range_text() == "[0, 1], < occupied_thresh"
    assert BY_NAME["footprint_m"].range_text() == "2 numbers or null, each > 0"
    from ibjps.search.presets import algorithm_names
    assert BY_NAME["global_planner"].choices == tuple(algorithm_names())
    unbounded = {s.name for s in TABLE if not s.has_range and not s.constraint}
    assert unbounded == {"global_frame", "odom_frames", "use_scan", "laser_x", "laser_y", "laser_yaw"}


# ----------------------------------------------------------------------------- generated files
def test_the_defaults_file_and_the_docs_page_are_generated_from_the_table():
    # regenerate both with: ibjps params --write
    assert DEFAULT_PARAMS_FILE.read_text(encoding="utf-8") == default_params_yaml()
    assert (ROOT / DOCS_PAGE).read_text(encoding="utf-8") == parameters_markdown()


def test_the_defaults_file_round_trips_and_says_unit_and_range():
    assert load_config(DEFAULT_PARAMS_FILE) == (FourWheelDiffDrive(), DWAParams())
    text = default_params_yaml()
    doc = yaml.safe_load(text)
    planner = parameter_table()
    assert doc == {s.name: list(s.default) if isinstance(s.default, tuple) else s.default for s in planner}
    lines = text.splitlines()
    for spec in planner:
        i = lines.index(next(li for li in lines if li.startswith(f"{spec.name}:")))
        j = i
        while lines[j - 1].startswith("# ") and not lines[j - 1].startswith("# ---"):
            j -= 1
        comment = " ".join(li[2:] for li in lines[j:i])
        tag = "; ".join(b for b in (spec.unit, spec.range_text()) if b)
        assert comment.startswith(f"[{tag}] " if tag else spec.description[:20]), spec.name
        assert " ".join(spec.description.split()[:6]) in comment, spec.name


def test_the_docs_page_has_a_row_per_parameter():
    page = parameters_markdown()
    for spec in TABLE:
        row = next(li for li in page.splitlines() if li.startswith(f"| `{spec.name}` |"))
        cells = [c.strip() for c in row.strip("|").split(" | ")]
        assert cells[2] == spec.unit and cells[1].strip("`") in (str(spec.default), "null", "[]", "true"), spec.name


# ----------------------------------------------------------------------------- checks generated from the table
def _outside(spec):
    """Values just outside each bound of ``spec`` (and a wrong choice, a wrong length)."""
    step = 1 if spec.kind.integer else 1e-9
    out = []
    if spec.gt is not None:
        out += [spec.gt, spec.gt - step]
    if spec.ge is not None:
        out.append(spec.ge - step)
        if spec.or_zero:
            out += [1] if spec.ge > 1 else []
    if spec.lt is not None:
        out += [spec.lt, spec.lt + step]
    if spec.le is not None:
        out.append(spec.le + step)
    if spec.choices is not None:
        out.append("no-such-" + str(spec.choices[0]))
    if spec.kind.sequence and spec.kind.number:
        out = [(v, v) if spec.kind.size == 2 else (v,) for v in out] + [(1.0,) * (spec.kind.size + 1)]
    return out


def _inside(spec):
    """Values on (closed) or just inside (open) each bound of ``spec``."""
    out = []
    if spec.gt is not None:
        out.append(spec.gt + 1 if spec.kind.integer else math.nextafter(float(spec.gt), math.inf))
    if spec.ge is not None:
        out.append(spec.ge)
    if spec.lt is not None:
        out.append(spec.lt - 1 if spec.kind.integer else math.nextafter(float(spec.lt), -math.inf))
    if spec.le is not None:
        out.append(spec.le)
    if spec.or_zero:
        out.append(0)
    out += list(spec.choices or ())
    if spec.kind.sequence and spec.kind.number:
        out = [(v,) * spec.kind.size for v in out]
    return out


@pytest.mark.parametrize("spec", RANGED, ids=lambda s: s.name)
def test_a_value_out_of_range_is_refused_with_the_parameter_name(spec):
    bad_values = _outside(spec)
    assert bad_values
    label = {"robot": "robot", "dwa": "DWA", "node": "node"}[spec.group]
    for bad in bad_values:
        assert not spec.accepts(bad), (spec.name, bad)
        with pytest.raises(ValueError, match=rf"^{label} parameter {spec.name} must be .*, got "):
            _construct(spec, bad)
        # and through the readers of parameter files, which name the file
        reader = split_params if spec.group == "node" else config_from_dict
        with pytest.raises(ValueError, match=rf"^p\.yaml: {label} parameter {spec.name} must be"):
            reader({spec.name: list(bad) if isinstance(bad, tuple) else bad}, "p.yaml")


@pytest.mark.parametrize("spec", RANGED, ids=lambda s: s.name)
def test_the_bounds_themselves_are_accepted_as_declared(spec):
    for good in _inside(spec):
        assert spec.accepts(good), (spec.name, good)
        if not spec.constraint:  # a rule with another parameter may refuse a bound with the other's default
            assert getattr(_construct(spec, good), spec.name) == good


@pytest.mark.parametrize("spec", [s for s in TABLE if s.kind.number], ids=lambda s: s.name)
def test_every_number_must_be_finite_and_every_count_whole(spec):
    label = {"robot": "robot", "dwa": "DWA", "node": "node"}[spec.group]
    for bad in (math.nan, math.inf, -math.inf, "x"):
        value = (bad,) * spec.kind.size if spec.kind.sequence else bad
        with pytest.raises(ValueError, match=rf"^{label} parameter {spec.name} must be"):
            _construct(spec, value)
    if spec.kind.integer:
        with pytest.raises(ValueError, match=rf"{spec.name} must be an integer, got 2.5"):
            _construct(spec, 2.5)


def test_the_rules_between_two_parameters_are_checked():
    with pytest.raises(ValueError, match="min_vel_x must be <= max_vel_x"):
        FourWheelDiffDrive(min_vel_x=1.0, max_vel_x=0.5)
    FourWheelDiffDrive(min_vel_x=0.5, max_vel_x=0.5)
    with pytest.raises(ValueError, match="free_thresh < occupied_thresh"):
        NodeParams(free_thresh=0.5, occupied_thresh=0.5)
    assert {s.name for s in TABLE if s.constraint} == {"min_vel_x", "occupied_thresh", "free_thresh"}


def test_a_parameter_must_be_declared_with_param():
    with pytest.raises(ValueError, match="description"):
        param(1.0, unit="m", doc=" ")
    with pytest.raises(ValueError, match="one lower bound"):
        param(1.0, unit="m", gt=0, ge=0, doc="two lower bounds")
    with pytest.raises(ValueError, match="or_zero"):
        param(1, unit="1", ge=0, or_zero=True, doc="0 is in the range anyway")

    @dataclasses.dataclass(frozen=True)
    class Plain:
        x: float = 1.0

    @dataclasses.dataclass(frozen=True)
    class Odd:
        x: complex = param(1j, unit="1", doc="a complex number, which no parameter is")

    with pytest.raises(TypeError, match="Plain.x is not declared"):
        specs(Plain, "g")
    with pytest.raises(TypeError, match="complex"):
        specs(Odd, "g")


# ----------------------------------------------------------------------------- the ROS node reads through the table
def test_the_node_reads_its_own_parameters_through_the_table():
    node, robot, params = split_params({"odom_frames": "odom", "laser_x": "0.2", "footprint_m": [0.6, 0.3],
                                        "unknown": "free", "sim_time": 3})
    assert node.odom_frames == ("odom",) and node.laser_x == 0.2 and isinstance(node.laser_x, float)
    assert node.unknown == "free" and robot.footprint_m == (0.6, 0.3) and params.sim_time == 3
    with pytest.raises(ValueError, match="^ros: node parameter odom_timeout must be positive, got 0.0$"):
        split_params({"odom_timeout": 0}, "ros")
    with pytest.raises(ValueError, match="unknown parameter.*laser_z"):
        split_params({"laser_z": 0.1})


# ----------------------------------------------------------------------------- the command line
def test_ibjps_params_prints_every_name_with_default_unit_and_range(capsys):
    code, out, _ = run(capsys, "params")
    assert code == 0
    for spec in TABLE:
        line = next(li for li in out.splitlines() if li.startswith(f"  {spec.name} = "))
        for bit in (spec.unit, spec.range_text()):
            assert bit in line, (spec.name, bit)
    code, out, _ = run(capsys, "params", "--group", "node")
    names = {li.split()[0] for li in out.splitlines() if li.startswith("  ") and not li.startswith("   ")}
    assert code == 0 and names == {s.name for s in node_parameter_table()}
    assert run(capsys, "params", "--yaml")[:2] == (0, default_params_yaml())
    assert run(capsys, "params", "--markdown")[:2] == (0, parameters_markdown())
    code, _, err = run(capsys, "params", "--yaml", "--group", "dwa")
    assert code == 2 and "--group only applies" in err


def test_ibjps_params_write_rewrites_both_files(capsys, monkeypatch, tmp_path):
    (tmp_path / "docs").mkdir()
    yaml_file = tmp_path / "default_params.yaml"
    yaml_file.write_text("stale\n")
    monkeypatch.setattr(local_params, "DEFAULT_PARAMS_FILE", yaml_file)
    monkeypatch.setattr(params_cmd, "source_root", lambda: tmp_path)
    code, out, _ = run(capsys, "params", "--write")
    assert code == 0 and out.count("wrote ") == 2
    assert yaml_file.read_text() == default_params_yaml()
    assert (tmp_path / DOCS_PAGE).read_text() == parameters_markdown()
    assert run(capsys, "params", "--write")[1].count("unchanged ") == 2


# ----------------------------------------------------------------------------- ROS 2 descriptors
#: the fields of rcl_interfaces/msg/ParameterDescriptor
DESCRIPTOR_FIELDS = {"name", "type", "description", "additional_constraints", "read_only", "dynamic_typing",
                     "floating_point_range", "integer_range"}
ROS2_TYPES = {"float": "PARAMETER_DOUBLE", "int": "PARAMETER_INTEGER", "str": "PARAMETER_STRING",
              "bool": "PARAMETER_BOOL", "tuple[str, ...]": "PARAMETER_STRING_ARRAY",
              "tuple[float, float] | None": "PARAMETER_DOUBLE_ARRAY"}


def _in_ros_range(desc, v) -> bool:
    ranges = desc["floating_point_range"] or desc["integer_range"]
    return not ranges or ranges[0]["from_value"] <= v <= ranges[0]["to_value"]


def test_the_ros2_descriptors_carry_type_unit_and_range():
    descs = ros2_parameter_descriptors()
    assert [d["name"] for d in descs] == [s.name for s in TABLE]
    for spec, d in zip(TABLE, descs, strict=True):
        assert set(d) - {"default"} <= DESCRIPTOR_FIELDS
        assert d["type"] == ROS2_TYPES[spec.type] and d["description"].startswith(spec.description)
        if spec.unit not in ("", "1"):
            assert d["description"].endswith(f"[{spec.unit}]")
        assert d["additional_constraints"] == spec.range_text()
        assert d["default"] == (list(spec.default) if isinstance(spec.default, tuple) else spec.default)
        if not spec.kind.number or spec.kind.sequence:
            assert not d["floating_point_range"] and not d["integer_range"]
            continue
        assert len(d["integer_range" if spec.kind.integer else "floating_point_range"]) == 1
        assert all(math.isfinite(v) for v in (d["floating_point_range"] or d["integer_range"])[0].values())
        # a ROS range is closed at both ends: it takes exactly what the spec takes around every bound
        probes = [spec.default] + _inside(spec) + [v for v in _outside(spec) if not isinstance(v, str)]
        for v in probes:
            if spec.or_zero:  # "0 or >= 2" is carried as its hull [0, ...] plus the words
                assert not spec.accepts(v) or _in_ros_range(d, v), (spec.name, v)
                assert "0 or" in d["additional_constraints"]
            else:
                assert _in_ros_range(d, v) == spec.accepts(v), (spec.name, v)


def test_the_descriptors_need_no_ros():
    code = ("import sys, ibjps.ros.node as n; d = n.ros2_parameter_descriptors(); "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('rospy', 'rclpy', 'rcl_interfaces', 'roslib')]; "
            "print(len(d), bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split(" ", 1) == [str(len(TABLE)), "[]\n"]


def test_the_cli_knows_the_groups_without_loading_the_tables():
    # `ibjps params --group` lists the groups before the tables are imported (start-up): the same names
    assert params_cmd.GROUPS == tuple(ROS_GROUP_TITLES)
    out = subprocess.run([sys.executable, "-c", "import sys, ibjps.cli; print('ibjps.local' in sys.modules)"],
                         capture_output=True, text=True, timeout=120, check=True).stdout.strip()
    assert out == "False", "import ibjps.cli loads the local planner (ibjps --help would pay for it)"

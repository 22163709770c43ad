"""``ibjps params``: every parameter (robot, DWA and navigator, ROS node) with its default, unit, range and
meaning, from the one place they are declared (:mod:`ibjps.local.paramspec`); also writes the two files
generated from those declarations, ``src/ibjps/local/default_params.yaml`` and ``docs/parameters.md``."""

from __future__ import annotations

import argparse
import textwrap
from pathlib import Path

from ibjps.cli._core import EXIT_OK, command

# lazy: the tables live in ibjps.local and ibjps.ros.node, whose packages load the local planner (and scipy,
# ~0.5 s): imported when the command runs, so that `ibjps --help` does not pay for them.

#: the parameter groups (the keys of ``ibjps.ros.node.ROS_GROUP_TITLES``; a test keeps them equal)
GROUPS = ("robot", "dwa", "node")

_DESCRIPTION = """\
Print every parameter with its default, [unit; allowed range] and meaning:
the robot (FourWheelDiffDrive) and the DWA and navigator (DWAParams), the
names of --params FILE for 'ibjps simulate' and 'ibjps ros', and the ROS
node's own (NodeParams, 'ibjps ros' only). Unit 1 is a plain number.

--yaml prints the defaults file (src/ibjps/local/default_params.yaml), a
starting point for --params FILE; --markdown the page docs/parameters.md.
--write rewrites both files from the declarations in the code (in a source
checkout); a test checks that they match."""

DOCS_INTRO = """\
# Parameters

Every parameter of the robot (`FourWheelDiffDrive`), the DWA and navigator (`DWAParams`) and the ROS node
(`NodeParams`), with its default, unit, allowed range and meaning. Generated from the one place each is
declared (`param(...)` in `src/ibjps/local/robot.py`, `src/ibjps/local/params.py` and
`src/ibjps/ros/node.py`, read back by `ibjps.local.params.parameter_table()` and
`ibjps.ros.node.ros_parameter_table()`) by `ibjps params --write`, which also writes
`src/ibjps/local/default_params.yaml`; a test keeps both equal to the code, so do not edit this page.

- The robot and DWA parameters are the names of `ibjps simulate --params FILE`, `ibjps.local.load_config`
  and `ibjps ros --params FILE` (any subset; an unknown name is an error). `ibjps params --yaml` prints
  the file of all defaults.
- The node's parameters apply to `ibjps ros` only ([ros.md](ros.md)).
- Unit `1` is a plain number (a count, weight or ratio). Every number must be finite; the range is on top
  of that, and a rule naming another parameter is checked too. The same rows give the ROS 2 parameter
  descriptors (`ibjps.ros.node.ros2_parameter_descriptors()`).
"""

#: where ``--write`` puts the docs page, relative to the source checkout
DOCS_PAGE = Path("docs") / "parameters.md"


def parameters_markdown() -> str:
    """The text of ``docs/parameters.md``: a table per group of :func:`ibjps.ros.node.ros_parameter_table`."""
    from ibjps.local.paramspec import params_markdown
    from ibjps.ros.node import ROS_GROUP_TITLES, ros_parameter_table

    return params_markdown(ros_parameter_table(), DOCS_INTRO, ROS_GROUP_TITLES)


def parameters_text(groups=None, width: int = 100) -> str:
    """The parameters of ``groups`` (default: all) for a terminal: per group a title, then per parameter
    ``name = default  [unit; range]`` and its meaning, indented."""
    from ibjps.local.paramspec import format_value
    from ibjps.ros.node import ROS_GROUP_TITLES, ros_parameter_table

    out = []
    group = None
    for spec in ros_parameter_table():
        if groups and spec.group not in groups:
            continue
        if spec.group != group:
            group = spec.group
            out += ["" if out else None, f"{ROS_GROUP_TITLES[group]}:"]
        tag = "; ".join(b for b in (spec.unit, spec.range_text()) if b)
        out.append(f"  {spec.name} = {format_value(spec.default)}" + (f"  [{tag}]" if tag else ""))
        out += textwrap.wrap(spec.description, width, initial_indent=" " * 6, subsequent_indent=" " * 6)
    return "\n".join(line for line in out if line is not None) + "\n"


def source_root() -> Path:
    """The source checkout this ibjps runs from (``--write`` writes there); ``ValueError`` if it is an
    installed copy."""
    from ibjps.local.params import DEFAULT_PARAMS_FILE

    root = Path(__file__).resolve().parents[3]
    if not ((root / "pyproject.toml").is_file() and (root / "docs").is_dir()
            and DEFAULT_PARAMS_FILE.resolve().is_relative_to(root)):
        raise ValueError(f"--write rewrites the files of a source checkout, and this ibjps runs from {root}, "
                         "which is not one (install it editable: pip install -e .)")
    return root


def write_generated() -> list[str]:
    """Rewrite ``default_params.yaml`` and ``docs/parameters.md`` from the declarations; one line per file
    saying whether it changed."""
    from ibjps.local.params import DEFAULT_PARAMS_FILE, default_params_yaml

    root = source_root()
    lines = []
    for path, text in ((DEFAULT_PARAMS_FILE, default_params_yaml()), (root / DOCS_PAGE, parameters_markdown())):
        old = path.read_text(encoding="utf-8") if path.exists() else None
        if old == text:
            lines.append(f"unchanged {path}")
        else:
            path.write_text(text, encoding="utf-8")
            lines.append(f"wrote {path}")
    return lines


def _args(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.add_argument("--group", action="append", choices=GROUPS,
                   help="only this group (repeatable; default: all)")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--yaml", action="store_true", help="print the defaults file (YAML) instead")
    what.add_argument("--markdown", action="store_true", help="print the docs page (Markdown) instead")
    what.add_argument("--write", action="store_true",
                      help="rewrite src/ibjps/local/default_params.yaml and docs/parameters.md from the code")


@command("params", help="list every robot, DWA and ROS node parameter: default, unit, range, meaning", args=_args,
         description=_DESCRIPTION)
def cmd_params(args) -> int:
    if args.group and (args.yaml or args.markdown or args.write):
        raise ValueError("--group only applies to the table (not to --yaml, --markdown or --write)")
    if args.write:
        print("\n".join(write_generated()))
    elif args.yaml:
        from ibjps.local.params import default_params_yaml

        print(default_params_yaml(), end="")
    elif args.markdown:
        print(parameters_markdown(), end="")
    else:
        print(parameters_text(args.group), end="")
    return EXIT_OK

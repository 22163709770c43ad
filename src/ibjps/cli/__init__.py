"""The ``ibjps`` command line: a thin layer over the library.

The command table, error handling and :func:`main` live in :mod:`ibjps.cli._core`; each group of
subcommands is one module here that registers its commands with :func:`command` when imported. The
import order below is the order of ``ibjps --help``. A new subcommand is a new module, added to the list.
"""

from ibjps.cli import maps_cmds as _maps_cmds  # noqa: E402,F401  (registers info, convert, maps)
from ibjps.cli import paper_cmds as _paper_cmds  # noqa: E402,F401  (registers demo, paper)
from ibjps.cli import plan_cmd as _plan_cmd  # noqa: E402,F401  (registers plan)
from ibjps.cli import simulate_cmd as _simulate_cmd  # noqa: E402,F401  (registers simulate)

# isort: split
from ibjps.cli import bench_cmd as _bench_cmd  # noqa: E402,F401  (registers bench; after plan in --help)
from ibjps.cli import ros_cmd as _ros_cmd  # noqa: E402,F401  (registers ros)

# isort: split
from ibjps.cli import params_cmd as _params_cmd  # noqa: E402,F401  (registers params; last in --help)

# isort: split
from ibjps.cli._core import COMMANDS, EXIT_OK, EXIT_USER_ERROR, PROG, build_parser, command, main, resolve_map
from ibjps.cli._core import user_error_message as user_error_message
from ibjps.cli.paper_cmds import run_demo as run_demo

__all__ = ["COMMANDS", "EXIT_OK", "EXIT_USER_ERROR", "PROG", "build_parser", "command", "main", "resolve_map",
           "run_demo"]

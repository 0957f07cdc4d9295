"""Command-line interface: ``ballbalancer COMMAND CASE [OPTIONS]`` (see :mod:`._app`)."""

from ._app import app as app
from ._app import main as main
from ._common import EXIT_INTERRUPTED as EXIT_INTERRUPTED
from ._common import EXIT_INVALID as EXIT_INVALID
from ._common import load_case_or_exit as load_case_or_exit

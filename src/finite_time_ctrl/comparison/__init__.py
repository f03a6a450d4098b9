"""Controllers compared under real conditions: ``compare`` and scenarios.

Each :class:`Scenario` is a set of study conditions (model mismatch,
wrong friction, sensor noise, quantization, delays, disturbances); the
comparison runs every controller through every scenario over Monte-Carlo
seeds on the study machinery and returns one tidy table. See
docs/compare.md.
"""

from ._outputs import COLUMNS, write_outputs
from ._run import compare, comparison_gains
from ._spec import read_scenarios
from .builtin import SCENARIOS, scenarios_for
from .scenario import Scenario

__all__ = [
    "COLUMNS",
    "SCENARIOS",
    "Scenario",
    "compare",
    "comparison_gains",
    "read_scenarios",
    "scenarios_for",
    "write_outputs",
]

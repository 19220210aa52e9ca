"""sdfast: standby positions and two-stage formation reconfiguration for UAV formations.

Between formation commands each UAV waits at a standby (SD) position close to every slot it
may be sent to next: the weighted geometric median of its slots. The numerics run in a Rust
core (``sdfast._core``); this package validates input and shapes the results.
"""

from ._core import __version__
from ._result import MedianResult, OptimizeResult
from .median import geometric_median

__all__ = ["MedianResult", "OptimizeResult", "__version__", "geometric_median"]

"""Import meshcat once, without the warning its own import raises.

meshcat 0.3.2 imports ``zmq.eventloop.ioloop``, which pyzmq >= 17 marks
deprecated with a DeprecationWarning at import time; under ``-W error``
that would make ``import finite_time_ctrl.viewer`` fail for a warning in
a third-party import we do not use (this package talks to the browser
without ZeroMQ).
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    warnings.filterwarnings(
        "ignore",
        message=r"zmq\.eventloop\.ioloop is deprecated",
        category=DeprecationWarning,
    )
    import meshcat  # noqa: F401
    import meshcat.geometry  # noqa: F401
    from pinocchio.visualize import MeshcatVisualizer  # noqa: F401

__all__ = ["MeshcatVisualizer", "meshcat"]

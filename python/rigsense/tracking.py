"""rigsense.tracking: objects on the table and a labelled GM-PHD tracker (docs/tracking.md).

- ``detect_table_objects(bgr)``: the white table (HSV, global V threshold, largest bright blob)
  and the objects on it (grey + Otsu blobs), report 001 §3.3.1;
- ``GmPhdOptions`` / ``GmPhdFilter``: the Gaussian-mixture PHD filter of Vo and Ma (2006),
  constant velocity, state [x, y, vx, vy], measurements [x, y], with labels, confirmation and
  measurement-driven birth;
- ``ospa``, ``ospa_components``, ``gospa``, ``ClearMot``: set and tracking metrics;
- ``TableObjectTracker``: detection + tracking + registered depth -> 3-D positions, heights above
  the fitted table plane, left/right slots and pick-up events;
- ``rigsense.table_sim``: synthetic table videos with ground truth.
"""
from ._tracking import (  # noqa: F401
    ClearMot,
    GmPhdFilter,
    GmPhdOptions,
    StepReport,
    TableDetection,
    TableDetectionOptions,
    TableFrame,
    TableObjectTracker,
    TableTrackerOptions,
    detect_table_objects,
    fit_table_plane,
    gospa,
    ospa,
    ospa_components,
)

__all__ = [
    "ClearMot", "GmPhdFilter", "GmPhdOptions", "StepReport", "TableDetection", "TableDetectionOptions",
    "TableFrame", "TableObjectTracker", "TableTrackerOptions", "detect_table_objects", "fit_table_plane",
    "gospa", "ospa", "ospa_components",
]


from . import _pickling  # noqa: E402  (results and models pickle)
_pickling.register_options(*_pickling.options_classes(globals()))

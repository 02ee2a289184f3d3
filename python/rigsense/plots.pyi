"""Type stubs of rigsense.plots."""
from pathlib import Path
from typing import Dict, Mapping, Optional, Tuple, Union

import numpy.typing as npt
from matplotlib.figure import Figure

PathLike = Union[str, Path, None]

def trajectory_scatter(points_in_world: npt.ArrayLike, horizontal: Tuple[str, str] = ...,
                       colour_by: Optional[npt.ArrayLike] = ..., sensors: Optional[Mapping[str, npt.ArrayLike]] = ...,
                       title: str = ..., path: PathLike = ...) -> Figure: ...
def joint_time_series(timestamps_s: npt.ArrayLike, joint_positions: npt.ArrayLike, axis: str = ...,
                      joint_name: str = ..., gap_s: float = ..., path: PathLike = ...) -> Figure: ...
def time_pie(seconds_per_category: Mapping[str, float], title: str = ..., path: PathLike = ...) -> Figure: ...

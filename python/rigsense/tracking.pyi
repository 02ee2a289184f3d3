"""Type stubs for rigsense.tracking (hand-written; see docs/tracking.md)."""
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

class GmPhdOptions:
    dt: float
    sigma_v: float
    sigma_z: float
    p_survival: float
    p_detection: float
    clutter_intensity: float
    prune_threshold: float
    merge_threshold: float
    max_components: int
    extract_threshold: float
    gate_threshold: float
    merge_style: str  # 'toolbox' | 'paper'
    merged_label: str  # 'heaviest' | 'oldest'
    labelled: bool
    confirm_frames: int
    split_confirm_frames: int
    confirm_weight: float
    max_coast_frames: int
    measurement_birth: bool
    birth_weight: float
    birth_sigma_position: float
    birth_sigma_velocity: float
    n_births: int
    def __init__(self, **kwargs: Any) -> None: ...
    def add_birth(self, weight: float, mean: npt.ArrayLike, cov: npt.ArrayLike) -> None: ...
    def check(self) -> None: ...
    @staticmethod
    def toolbox_scenario() -> "GmPhdOptions": ...

class StepReport:
    n_measurements: int
    n_rejected: int
    n_gated: int
    n_after_update: int
    n_after_prune: int
    n_after_merge: int
    n_components: int

class GmPhdFilter:
    def __init__(self, options: GmPhdOptions) -> None: ...
    def predict(self) -> None: ...
    def update(self, measurements: npt.ArrayLike) -> StepReport: ...
    def step(self, measurements: npt.ArrayLike) -> StepReport: ...
    def estimates(self) -> Tuple[npt.NDArray[np.int64], FloatArray]: ...
    def estimate_weights(self) -> FloatArray: ...
    def components(self) -> Tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.int64]]: ...
    def reset(self) -> None: ...

def ospa(X: npt.ArrayLike, Y: npt.ArrayLike, c: float = 100.0, p: float = 1.0) -> float: ...
def ospa_components(X: npt.ArrayLike, Y: npt.ArrayLike, c: float = 100.0, p: float = 1.0) -> Tuple[float, float, float]: ...
def gospa(X: npt.ArrayLike, Y: npt.ArrayLike, c: float = 100.0, p: float = 1.0) -> Dict[str, float]: ...

class ClearMot:
    def __init__(self, threshold: float) -> None: ...
    def add_frame(self, truth_ids: List[int], truth_points: npt.ArrayLike, track_ids: List[int],
                  track_points: npt.ArrayLike) -> None: ...
    def result(self) -> Dict[str, Any]: ...

class TableDetectionOptions:
    table_value_threshold: int
    min_table_value: int
    min_table_fraction: float
    table_margin_px: int
    edge_band_px: int
    min_object_area_px: float
    max_object_fraction: float
    min_contrast: float
    open_px: int
    def __init__(self, **kwargs: Any) -> None: ...
    def check(self) -> None: ...

class TableDetection:
    success: bool
    table_found: bool
    table_mask: Optional[npt.NDArray[np.uint8]]
    table_outline: npt.NDArray[np.int32]
    centres: FloatArray
    areas: FloatArray
    bboxes: npt.NDArray[np.int32]
    edge_centres: FloatArray
    edge_bboxes: npt.NDArray[np.int32]
    object_mask: Optional[npt.NDArray[np.uint8]]
    grey_threshold: float
    contrast: float

def detect_table_objects(bgr: npt.NDArray[np.uint8], options: Optional[TableDetectionOptions] = None) -> TableDetection: ...

class TableTrackerOptions:
    detection: TableDetectionOptions
    filter: GmPhdOptions
    lift_threshold_m: float
    rest_frames: int
    depth_window_px: int
    def __init__(self, **kwargs: Any) -> None: ...

class TableFrame:
    success: bool
    ids: npt.NDArray[np.int64]
    centres: FloatArray
    positions: FloatArray
    heights: FloatArray
    slots: List[float]
    events: List[Tuple[int, int, str]]
    detections: FloatArray
    hands: npt.NDArray[np.int32]
    plane: Tuple[bool, FloatArray, float, float]

class TableObjectTracker:
    def __init__(self, options: Optional[TableTrackerOptions] = None) -> None: ...
    def process(self, bgr: npt.NDArray[np.uint8], registered_depth: Optional[npt.NDArray[np.float32]] = None,
                K: Optional[npt.ArrayLike] = None) -> TableFrame: ...
    def refresh_table(self) -> None: ...

def fit_table_plane(points: npt.ArrayLike, iterations: int = 200, inlier_threshold_m: float = 0.01,
                    seed: int = 1) -> Tuple[bool, FloatArray, float, int, float]: ...

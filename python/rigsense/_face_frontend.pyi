"""Stubs of rigsense._face_frontend (issue 4): detection, landmarks, head pose, camera scoring/selection."""
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

class FaceDetectorOptions:
    cascade: str
    scale_factor: float
    min_neighbors: int
    min_size_px: int
    max_size_px: int
    equalize_histogram: bool
    max_faces: int
    confidence_offset: float
    confidence_scale: float
    max_detection_width_px: int
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class FaceDetection:
    """Unpacks as (x, y, w, h, score), the tuple it replaced."""
    x: int
    y: int
    w: int
    h: int
    box: Tuple[int, int, int, int]
    score: float
    confidence: float
    def __len__(self) -> int: ...
    def __getitem__(self, index: Union[int, slice]) -> Any: ...
    def __iter__(self) -> Iterator[Union[int, float]]: ...

class FaceDetector:
    def __init__(self, options: FaceDetectorOptions = ...) -> None: ...
    @property
    def cascade_path(self) -> str: ...
    def detect(self, image: npt.NDArray[np.uint8]) -> List[FaceDetection]: ...

def detect_faces(
    image: npt.NDArray[np.uint8], options: Optional[FaceDetectorOptions] = None
) -> List[FaceDetection]: ...

class CheckedFaceDetection:
    """Unpacks as (x, y, w, h, score, evidence), the tuple it replaced."""
    x: int
    y: int
    w: int
    h: int
    box: Tuple[int, int, int, int]
    score: float
    evidence: str
    confidence: float
    primary_score: float
    checker_score: float
    def __len__(self) -> int: ...
    def __getitem__(self, index: Union[int, slice]) -> Any: ...
    def __iter__(self) -> Iterator[Union[int, float, str]]: ...

class CheckedFaceDetectorOptions:
    primary: FaceDetectorOptions
    checker: FaceDetectorOptions
    checker_width_in_primary: float
    checker_drop_in_primary: float
    min_iou: float
    keep_checker_only: bool
    keep_primary_only: bool
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class CheckedFaceDetector:
    def __init__(self, options: CheckedFaceDetectorOptions = ...) -> None: ...
    def detect(self, image: npt.NDArray[np.uint8]) -> List[CheckedFaceDetection]: ...

NEURAL_FACE_KEYPOINTS: Tuple[str, ...]

class NeuralFaceDetectorOptions:
    model_dir: str
    model: str  # "short_range" | "full_range"
    score_threshold: float
    nms_iou: float
    max_faces: int
    tiles: bool
    threads: int
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class NeuralFaceDetection:
    box: Tuple[float, float, float, float]
    confidence: float
    keypoints: npt.NDArray[np.float64]  # (6, 2) pixels, NEURAL_FACE_KEYPOINTS order
    cascade_box: Tuple[int, int, int, int]

class NeuralFaceDetector:
    def __init__(self, options: NeuralFaceDetectorOptions = ...) -> None: ...
    @staticmethod
    def default(model: str = "short_range") -> "NeuralFaceDetector": ...
    def detect(self, image: npt.NDArray[np.uint8]) -> List[NeuralFaceDetection]: ...
    @property
    def options(self) -> NeuralFaceDetectorOptions: ...

def default_face_detection_model_dir() -> str: ...

Box = Sequence[float]  # (x, y, w, h) pixels

class LandmarkDetector:
    """68 FG-NET landmarks from an image and a face box (SDM, or a wrapped callable)."""
    @staticmethod
    def default() -> "LandmarkDetector": ...
    @staticmethod
    def turned() -> "LandmarkDetector": ...
    @staticmethod
    def named(name_or_file: str) -> "LandmarkDetector": ...
    @staticmethod
    def load(path: str) -> "LandmarkDetector": ...
    @staticmethod
    def from_function(
        function: Callable[[npt.NDArray[np.uint8], Tuple[int, int, int, int]], npt.ArrayLike]
    ) -> "LandmarkDetector": ...
    @property
    def path(self) -> str: ...
    @property
    def num_stages(self) -> int: ...
    def fit(self, image: npt.NDArray[np.uint8], box: Box) -> npt.NDArray[np.float64]: ...
    def initial_shape(self, box: Box) -> npt.NDArray[np.float64]: ...

class HeadPoseMethod:
    posit_refined: "HeadPoseMethod"
    epnp_refined: "HeadPoseMethod"
    posit: "HeadPoseMethod"

class HeadPoseResult:
    success: bool
    yaw_rad: float
    pitch_rad: float
    roll_rad: float
    rms_residual_px: float
    rms_residual_per_iod: float
    message: str
    @property
    def R(self) -> npt.NDArray[np.float64]: ...
    @property
    def t_m(self) -> npt.NDArray[np.float64]: ...
    @property
    def yaw_deg(self) -> float: ...
    @property
    def pitch_deg(self) -> float: ...
    @property
    def roll_deg(self) -> float: ...

def face_model_points() -> Tuple[List[int], npt.NDArray[np.float64]]: ...
def head_pose(
    landmarks: npt.ArrayLike, K: npt.ArrayLike, method: HeadPoseMethod = ...
) -> HeadPoseResult: ...

class MultiViewHeadPoseResult:
    success: bool
    view_used: List[bool]
    head_in_camera_m: List[npt.NDArray[np.float64]]
    reference_view: int
    views_used: int
    rms_residual_px: float
    iterations: int
    message: str
    @property
    def world_from_head(self) -> npt.NDArray[np.float64]: ...

def head_pose_multi_view(
    views: Sequence[Tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike]],
    max_view_disagreement_deg: float = 30.0,
    reference_view: int = -1,
) -> MultiViewHeadPoseResult: ...
def euler_from_rotation(R: npt.ArrayLike) -> Tuple[float, float, float]: ...
def rotation_from_euler(yaw_rad: float, pitch_rad: float, roll_rad: float) -> npt.NDArray[np.float64]: ...

class FrontalMeasure:
    yaw: "FrontalMeasure"
    line_of_sight: "FrontalMeasure"

class CameraSelectorOptions:
    frontal_measure: FrontalMeasure
    switch_margin: float
    switch_frames: int
    w_detection: float
    w_yaw: float
    w_shape: float
    shape_sigma: float
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class CameraSelection:
    id: int
    state: int
    score: float
    switched: bool
    @property
    def scores(self) -> Dict[int, float]: ...
    @property
    def frontal_angles_rad(self) -> Dict[int, float]: ...
    @property
    def yaws_rad(self) -> Dict[int, float]: ...
    def as_list(self) -> List[int]: ...

class CameraSelector:
    """Of landmarks only; rigsense.face.CameraSelector (face.py) also takes images."""
    def __init__(
        self, cameras: Dict[int, npt.ArrayLike], options: Optional[CameraSelectorOptions] = None
    ) -> None: ...
    def update(
        self, views: Dict[int, Union[None, npt.ArrayLike, Tuple[npt.ArrayLike, float]]]
    ) -> CameraSelection: ...
    def reset(self) -> None: ...

class FaceTrackerOptions:
    detect_every: int
    min_confidence: float
    max_forward_backward_px: float
    klt_window_px: int
    klt_pyramid_levels: int
    tracking_margin: float
    detector: FaceDetectorOptions
    landmark_model: str
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class FaceTrackerResult:
    @property
    def stage(self) -> str: ...  # "detection", "tracking" or "lost"
    @property
    def landmarks(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def box(self) -> Optional[Tuple[int, int, int, int]]: ...
    @property
    def confidence(self) -> float: ...
    @property
    def tracking_confidence(self) -> float: ...
    @property
    def time_ms(self) -> float: ...

class FaceTracker:
    """Detection (cascade + SDM fit) every detect_every frames; KLT + SDM refine in between."""
    def __init__(self, options: Optional[FaceTrackerOptions] = None) -> None: ...
    def update(self, image: npt.NDArray[np.uint8]) -> FaceTrackerResult: ...
    def reset(self) -> None: ...
    def set_expected_face_px(self, point_px: Optional[npt.ArrayLike]) -> None: ...

"""Type stub of rigsense._face_eyes (re-exported by rigsense.face): eye centres, gaze, mutual gaze."""
from typing import Any, Dict, Iterator, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Region = Tuple[int, int, int, int]

class EyeCentreResult:
    """Unpacks as (x, y, radius, confidence), the tuple it replaced."""
    success: bool
    x: float
    y: float
    centre_px: Tuple[float, float]
    radius_px: float
    confidence: float
    message: str
    def __bool__(self) -> bool: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: Union[int, slice]) -> Any: ...
    def __iter__(self) -> Iterator[float]: ...

EyeCentre = EyeCentreResult
Point = Tuple[float, float]

class ConvolutionMode:
    automatic: "ConvolutionMode"
    direct: "ConvolutionMode"
    fft: "ConvolutionMode"

class ImprovedIdoOptions:
    r_min_px: float
    r_max_px: float
    r_min_per_region_width: float
    r_max_per_region_width: float
    centre_weight: float
    arc_half_angle_deg: float
    ring_thickness_px: float
    denominator_offset: float
    pre_blur_sigma_px: float
    glint_removal_radius_px: float
    centre_blur_sigma_px: float
    black_level_percentile: float
    position_prior_weight: float
    position_prior_sigma_per_region_size: float
    subpixel: bool
    min_contrast: float
    contrast_for_full_confidence: float
    convolution: ConvolutionMode
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class DaugmanOptions:
    r_min_px: float
    r_max_px: float
    r_min_per_region_width: float
    r_max_per_region_width: float
    radius_step_px: float
    angle_step_deg: float
    arc_half_angle_deg: float
    gaussian_sigma_steps: float
    pre_blur_sigma_px: float
    subpixel: bool
    min_contrast: float
    contrast_for_full_confidence: float
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class TimmBarthOptions:
    scaled_width_px: int
    gradient_margin_per_region_width: float
    gradient_threshold_std: float
    weight_blur_sigma_px: float
    use_dark_centre_weight: bool
    subpixel: bool
    objective_for_full_confidence: float
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

Options = Union[None, dict, ImprovedIdoOptions, DaugmanOptions, TimmBarthOptions]

def eye_region_from_corners(
    outer_xy: Sequence[float],
    inner_xy: Sequence[float],
    width_per_corner_distance: float = 0.7,
    height_per_corner_distance: float = 0.45,
    up_shift_per_corner_distance: float = 0.08,
) -> Region: ...
def eye_region_from_contour(contour_xy: npt.ArrayLike) -> Tuple[Region, float]: ...
def eye_regions_from_face_box(face_box: Sequence[int]) -> Tuple[Region, Region]: ...
def eye_centre(
    gray: npt.NDArray[np.uint8], region: Sequence[float], method: str = "ido", options: Options = None
) -> EyeCentre: ...
def eye_centres_in_face(
    gray: npt.NDArray[np.uint8],
    face_box: Sequence[float],
    method: str = "ido",
    options: Options = None,
    eye_cascade_path: Optional[str] = None,
) -> Tuple[EyeCentre, EyeCentre]: ...
def pupil_displacement(
    pupil_xy: Sequence[float], corner_a_xy: Sequence[float], corner_b_xy: Sequence[float], eye_height_px: float = 0.0
) -> Tuple[float, float]: ...
def gaze_angles(
    pupil_xy: Sequence[float],
    corner_a_xy: Sequence[float],
    corner_b_xy: Sequence[float],
    gamma: float = 2.0,
    epsilon: float = 2.0,
    theta_bias: float = 0.0,
    phi_bias: float = 0.0,
    eye_height_px: float = 0.0,
) -> Tuple[float, float]: ...
def calibrate_gaze(
    displacements: npt.ArrayLike,
    true_angles_rad: npt.ArrayLike,
    fit_biases: bool = False,
    fit_gains: bool = True,
    gamma: float = 2.0,
    epsilon: float = 2.0,
) -> dict: ...
def gaze_direction(angles_rad: Sequence[float], world_from_head: object = None) -> npt.NDArray[np.float64]: ...
def gaze_ray(
    K: npt.ArrayLike,
    pupil_xy: Sequence[float],
    depth_m: float,
    world_from_cam: object = None,
    world_from_head: object = None,
    angles_rad: Sequence[float] = (0.0, 0.0),
) -> Optional[Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...
def intersect_plane(
    origin: npt.ArrayLike, direction: npt.ArrayLike, plane_points: npt.ArrayLike
) -> Optional[npt.NDArray[np.float64]]: ...
def angle_to_target_deg(origin: npt.ArrayLike, direction: npt.ArrayLike, target: npt.ArrayLike) -> float: ...
def mutual_gaze(
    origin: npt.ArrayLike, direction: npt.ArrayLike, robot_head: npt.ArrayLike, tolerance_deg: float = 10.0
) -> bool: ...

class MutualGazeTracker:
    def __init__(
        self, enter_tolerance_deg: float = 10.0, exit_tolerance_deg: float = 14.0, frames_to_switch: int = 2
    ) -> None: ...
    def update(
        self, origin: Optional[npt.ArrayLike], direction: Optional[npt.ArrayLike], robot_head: npt.ArrayLike
    ) -> bool: ...
    @property
    def state(self) -> bool: ...
    @property
    def last_angle_deg(self) -> float: ...
    def reset(self) -> None: ...

class PupilRefinerGeometry:
    corner_distance_px: float
    patch_width_px: int
    patch_height_px: int
    hog_cell_px: int
    intensity_width_px: int
    intensity_height_px: int
    max_shift_per_corner_distance: float
    def __init__(self) -> None: ...
    @property
    def feature_count(self) -> int: ...
    def check(self) -> None: ...

class PupilRefinerTrainingOptions:
    geometry: PupilRefinerGeometry
    stages: int
    starts_per_eye: int
    start_jitter_px: float
    ridge: float
    seed: int
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

class PupilRefiner:
    def __init__(self) -> None: ...
    @staticmethod
    def train(
        eyes: Sequence[Tuple[npt.ArrayLike, Point, Point, Point, Point]],
        options: Union[None, PupilRefinerTrainingOptions, Dict[str, Any]] = None,
    ) -> "PupilRefiner": ...
    def refine(self, gray: npt.ArrayLike, outer_xy: Point, inner_xy: Point, start_xy: Point) -> Tuple[float, float]: ...
    @property
    def trained(self) -> bool: ...
    @property
    def stages(self) -> int: ...
    @property
    def geometry(self) -> PupilRefinerGeometry: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def load(path: str) -> "PupilRefiner": ...
    @staticmethod
    def default() -> "PupilRefiner": ...

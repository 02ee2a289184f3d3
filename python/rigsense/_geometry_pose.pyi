"""Type stubs of rigsense._geometry_pose (re-exported by rigsense.geometry). See docs/geometry-pose.md."""
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

from .geometry import Rig, RigidTransform

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

class Pose:
    """cam_from_world: x_cam = R x_world + t."""
    @overload
    def __init__(self, cam_from_world: RigidTransform) -> None: ...
    @overload
    def __init__(self, result: "PoseResult") -> None: ...
    @property
    def R(self) -> FloatArray: ...
    @property
    def t(self) -> FloatArray: ...
    @property
    def cam_from_world(self) -> RigidTransform: ...
    @property
    def world_from_cam(self) -> RigidTransform: ...
    @property
    def centre_in_world(self) -> FloatArray: ...

class PoseResult:
    success: bool
    pose: Pose
    inlier_mask: BoolArray
    reprojection_errors_px: FloatArray
    num_inliers: int
    iterations: int
    rms_inlier_error_px: float
    message: str
    # Pose's accessors (raise ValueError when success is False)
    @property
    def R(self) -> FloatArray: ...
    @property
    def t(self) -> FloatArray: ...
    @property
    def cam_from_world(self) -> RigidTransform: ...
    @property
    def world_from_cam(self) -> RigidTransform: ...
    @property
    def centre_in_world(self) -> FloatArray: ...
    def __bool__(self) -> bool: ...

class RobustPnPOptions:
    threshold_px: float
    noise_sigma_px: float
    inlier_probability: float
    confidence: float
    min_iterations: int
    max_iterations: int
    min_inliers: int
    seed: int
    sprt: bool
    local_optimisation: bool
    local_refinement_iterations: int
    refinement_max_iterations: int
    def __init__(self, **kwargs: Any) -> None: ...
    def inlier_threshold(self) -> float: ...
    def check(self) -> None: ...

def epnp(points_world: npt.ArrayLike, pixels: npt.ArrayLike, K: npt.ArrayLike, gauss_newton: bool = ...,
         control_point_signs: int = ..., dist_coeffs: Optional[npt.ArrayLike] = ...) -> PoseResult: ...
def refine_pose(pose: Union[Pose, PoseResult], points_world: npt.ArrayLike, pixels: npt.ArrayLike, K: npt.ArrayLike,
                loss: str = ..., loss_scale_px: float = ..., max_iterations: int = ...,
                mask: Optional[npt.ArrayLike] = ..., dist_coeffs: Optional[npt.ArrayLike] = ...) -> PoseResult: ...
def solve_pnp_resampled(points_world: npt.ArrayLike, pixels: npt.ArrayLike, K: npt.ArrayLike,
                        threshold_px: float = ..., seed: int = ..., max_outlier_fraction: float = ...,
                        subset_fraction: float = ..., max_loops: int = ...,
                        dist_coeffs: Optional[npt.ArrayLike] = ...) -> PoseResult: ...
def solve_pnp_robust(points_world: npt.ArrayLike, pixels: npt.ArrayLike, K: npt.ArrayLike,
                     threshold_px: Optional[float] = ..., seed: Optional[int] = ...,
                     options: Optional[RobustPnPOptions] = ...,
                     dist_coeffs: Optional[npt.ArrayLike] = ...) -> PoseResult: ...
def posit(points_model: npt.ArrayLike, pixels: npt.ArrayLike, K: npt.ArrayLike, max_iterations: int = ...,
          epsilon_tolerance: float = ..., reference_index: int = ...,
          dist_coeffs: Optional[npt.ArrayLike] = ...) -> PoseResult: ...
def p3p(points_world: npt.ArrayLike, bearings: npt.ArrayLike) -> List[RigidTransform]: ...
def synthetic_pnp(num_points: int = ..., noise_sigma_px: float = ..., outlier_fraction: float = ...,
                  planar: bool = ..., seed: int = ...) -> Dict[str, Any]: ...
def calibrate_rig(rig: Rig, depth: npt.NDArray[Any], pairs: Union[str, Sequence[Tuple[str, float, float, float, float]]],
                  kinect_id: str = ..., method: str = ..., threshold_px: float = ..., seed: int = ...,
                  depth_window_px: int = ...) -> Tuple[Rig, List[Dict[str, Any]], str]: ...

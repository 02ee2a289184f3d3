"""Type stubs of rigsense.draw (hand-written; see draw.py and docs/draw.md)."""
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from ._geometry import Rig, RigidTransform

Image = npt.NDArray[np.uint8]  # (H, W, 3) BGR, C-contiguous, drawn on in place
Colour = Tuple[float, float, float]  # BGR
Pose = Union[RigidTransform, npt.ArrayLike, Tuple[npt.ArrayLike, npt.ArrayLike]]

BONES: Dict[str, List[Tuple[int, int]]]

def project(points: npt.ArrayLike, K: npt.ArrayLike, cam_from_points: Optional[Pose] = ...) -> np.ndarray: ...
def direction_from_angles(angles_rad: npt.ArrayLike) -> np.ndarray: ...
def draw_faces(image: Image, boxes: Union[npt.ArrayLike, Sequence[Any]], ids: Optional[Sequence[int]] = ...,
               confidences: Optional[npt.ArrayLike] = ..., labels: Optional[Sequence[str]] = ...,
               colour: Colour = ..., thickness: Optional[int] = ..., font_scale: Optional[float] = ...) -> Image: ...
def draw_landmarks(image: Image, landmarks: npt.ArrayLike, colour: Colour = ..., radius: Optional[int] = ...,
                   connect: bool = ..., thickness: Optional[int] = ...) -> Image: ...
def draw_eyes(image: Image, centres: npt.ArrayLike, radii: Optional[npt.ArrayLike] = ..., colour: Colour = ...,
              thickness: Optional[int] = ..., marker_size: Optional[int] = ...) -> Image: ...
def draw_gaze(image: Image, eyes: npt.ArrayLike, directions: Optional[npt.ArrayLike] = ...,
              angles_rad: Optional[npt.ArrayLike] = ..., K: Optional[npt.ArrayLike] = ...,
              cam_from_world: Optional[Pose] = ..., length_m: float = ..., length_px: Optional[float] = ...,
              colour: Colour = ..., thickness: Optional[int] = ...) -> Image: ...
def draw_head_pose_axes(image: Image, R: npt.ArrayLike, t: npt.ArrayLike, K: npt.ArrayLike, length_m: float = ...,
                        colours: Sequence[Colour] = ..., thickness: Optional[int] = ...) -> Image: ...
def draw_skeleton(image: Image, joints: Union[npt.ArrayLike, Any], joint_set: Optional[str] = ...,
                  K: Optional[npt.ArrayLike] = ..., cam_from_joints: Optional[Pose] = ...,
                  confidence: Optional[npt.ArrayLike] = ..., min_confidence: float = ..., colour: Colour = ...,
                  joint_colour: Colour = ..., label: Optional[str] = ..., thickness: Optional[int] = ...) -> Image: ...
def draw_objects(image: Image, positions: npt.ArrayLike, ids: Optional[Sequence[int]] = ...,
                 K: Optional[npt.ArrayLike] = ..., cam_from_world: Optional[Pose] = ...,
                 boxes: Optional[npt.ArrayLike] = ..., colour: Optional[Colour] = ..., radius: Optional[int] = ...,
                 thickness: Optional[int] = ...) -> Image: ...
def draw_extracted(image: Image, rows: Union[Mapping[str, Any], Sequence[Mapping[str, Any]]],
                   K: Optional[npt.ArrayLike] = ..., thickness: Optional[int] = ...) -> Image: ...
def draw_rig(rig: Union[Rig, str, Path], table: Optional[npt.ArrayLike] = ...,
             skeletons: Optional[npt.ArrayLike] = ..., joint_set: Optional[str] = ..., depth_m: float = ...,
             up: str = ..., ax: Optional[Any] = ..., title: Optional[str] = ...,
             path: Union[str, Path, None] = ...) -> Figure: ...

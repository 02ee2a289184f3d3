"""Stubs of rigsense.world (hand-written; the implementation is the compiled rigsense._world)."""
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from rigsense.geometry import RigidTransform, Rig

ArrayLike = npt.ArrayLike
JOINT_NAMES: List[str]

class Eyes:
    left_in_world: np.ndarray
    right_in_world: np.ndarray
    def __init__(self, left_in_world: ArrayLike, right_in_world: ArrayLike) -> None: ...

class Gaze:
    origin_in_world: np.ndarray
    direction_in_world: np.ndarray
    def __init__(self, origin_in_world: ArrayLike, direction_in_world: ArrayLike) -> None: ...

class SoundDirection:
    horizontal_rad: float
    vertical_rad: float
    level_db: float
    confidence: float
    def __init__(self, horizontal_rad: float, vertical_rad: float = 0.0, level_db: float = 0.0,
                 confidence: float = 1.0) -> None: ...

class TrackedObject:
    id: int
    position_in_world: np.ndarray
    def __init__(self, id: int, position_in_world: ArrayLike) -> None: ...

class Plane:
    normal: np.ndarray
    offset: float
    def __init__(self, normal: ArrayLike, offset: float) -> None: ...
    @staticmethod
    def through(p0: ArrayLike, p1: ArrayLike, p2: ArrayLike, up_in_world: ArrayLike = ...) -> "Plane": ...
    def signed_distance(self, x: ArrayLike) -> float: ...

class Region:
    def __init__(self, min_in_world: ArrayLike, max_in_world: ArrayLike) -> None: ...
    def contains(self, x: ArrayLike) -> bool: ...

class PrimitiveOptions:
    up_in_world: np.ndarray
    mutual_gaze_max_angle_rad: float
    mutual_gaze_radius_m: float
    sound_threshold_db: float
    sound_middle_half_width_rad: float
    lift_threshold_m: float
    identify_max_distance_m: float
    waving_window_s: float
    waving_min_amplitude_m: float
    waving_min_reversals: int
    def __init__(self, **options: object) -> None: ...
    def check(self) -> None: ...

class WorldSnapshot:
    sequence: int
    selected_camera: Optional[int]
    eyes: Optional[Eyes]
    world_from_head: Optional[RigidTransform]
    faces_in_world: Optional[np.ndarray]
    gaze: Optional[Gaze]
    head_in_world: Optional[np.ndarray]
    robot_head_in_world: Optional[np.ndarray]
    sound: Optional[SoundDirection]
    face_source: Optional[int]
    skeleton_in_world: Optional[np.ndarray]
    objects: Optional[List[TrackedObject]]
    face_id: Optional[int]
    expression_id: Optional[int]
    voice_id: Optional[int]
    speech: Optional[Tuple[int, str]]
    sensor_poses: Dict[str, RigidTransform]
    skeleton_history_length: int
    people: Optional[List[Dict[str, object]]]
    def object_history(self, object_id: int) -> Optional[Tuple[np.ndarray, np.ndarray]]: ...

class WorldState:
    def __init__(self, object_history_length: int = 600, skeleton_history_length: int = 300) -> None: ...
    def snapshot(self) -> WorldSnapshot: ...
    def set_selected_camera(self, timestamp_s: float, camera: int) -> None: ...
    def set_eyes(self, timestamp_s: float, left_in_world: ArrayLike, right_in_world: ArrayLike) -> None: ...
    def set_head_pose(self, timestamp_s: float, world_from_head: Union[RigidTransform, ArrayLike]) -> None: ...
    def set_faces(self, timestamp_s: float, faces_in_world: ArrayLike, face_source: int = -1) -> None: ...
    def set_gaze(self, timestamp_s: float, origin_in_world: ArrayLike, direction_in_world: ArrayLike) -> None: ...
    def set_sensor_poses(self, world_from_sensor: Dict[str, RigidTransform]) -> None: ...
    def set_head(self, timestamp_s: float, head_in_world: ArrayLike) -> None: ...
    def set_hands(self, timestamp_s: float, left_in_world: ArrayLike, right_in_world: ArrayLike) -> None: ...
    def set_robot_head(self, timestamp_s: float, robot_head_in_world: ArrayLike) -> None: ...
    def set_sound(self, timestamp_s: float, sound: SoundDirection) -> None: ...
    def set_table(self, timestamp_s: float, points: ArrayLike) -> None: ...
    def set_skeleton(self, timestamp_s: float, joints_in_world: ArrayLike, tracked: bool = True) -> None: ...
    def set_people(self, timestamp_s: float, ids: Sequence[int], joints_in_world: Sequence[ArrayLike],
                   child_id: int = -1) -> None: ...
    def set_objects(self, timestamp_s: float, ids: Sequence[int], positions_in_world: ArrayLike) -> None: ...
    def set_face_id(self, timestamp_s: float, face_id: int) -> None: ...
    def set_expression_id(self, timestamp_s: float, expression_id: int) -> None: ...
    def set_voice_id(self, timestamp_s: float, voice_id: int) -> None: ...
    def set_speech(self, timestamp_s: float, speech_id: int, text: str = "") -> None: ...
    def invalidate(self, entry: str, timestamp_s: float) -> None: ...

class SessionIssue:
    file: str
    line: int
    message: str

class Stream:
    sensor: str
    kind: str
    name: str
    index_file: str
    timestamps_s: np.ndarray
    files: List[str]
    columns: List[str]
    values: np.ndarray
    joints: np.ndarray
    tracked: List[bool]
    bodies: List[Dict[int, np.ndarray]]
    audio_info: Optional[Dict[str, object]]
    def __len__(self) -> int: ...

class Session:
    version: int
    root: str
    name: str
    rig: Rig
    duration_s: float
    streams: List[Stream]
    issues: List[SessionIssue]
    def find(self, sensor: str, kind: str) -> Optional[Stream]: ...
    def find_log(self, name: str) -> Optional[Stream]: ...

def open_session(directory: str, verify_last_frame: bool = True, check_frame_files: bool = True,
                 require_all_streams: bool = False) -> Session: ...
def read_colour(file: str) -> np.ndarray: ...
def read_depth(file: str) -> np.ndarray: ...
def read_audio(stream: Stream) -> Tuple[np.ndarray, int, float]: ...

class SessionWriter:
    directory: str
    def __init__(self, directory: str, rig: Rig, name: str = "session", colour_format: str = "jpg",
                 jpeg_quality: int = 90, duration_s: float = 0.0) -> None: ...
    def add_colour(self, sensor: str, timestamp_s: float, image: np.ndarray) -> None: ...
    def add_depth(self, sensor: str, timestamp_s: float, depth: np.ndarray) -> None: ...
    def add_audio(self, sensor: str, start_timestamp_s: float, samples: np.ndarray, sample_rate_hz: int) -> None: ...
    def add_skeleton(self, sensor: str, timestamp_s: float, joints_in_sensor: ArrayLike, tracked: bool = True,
                     body_id: int = -1, others: Sequence[Tuple[int, ArrayLike]] = ...) -> None: ...
    def add_log(self, name: str, timestamp_s: float, values: Sequence[float], columns: Sequence[str]) -> None: ...
    def set_duration(self, duration_s: float) -> None: ...
    def close(self) -> None: ...
    def __enter__(self) -> "SessionWriter": ...
    def __exit__(self, *args: object) -> None: ...

class primitives:  # a submodule: rigsense.world.primitives
    @staticmethod
    def checkMutualGaze(world, options: Optional[PrimitiveOptions] = None) -> "primitives.MutualGazeResult": ...
    @staticmethod
    def getArmAngle(world, options: Optional[PrimitiveOptions] = None) -> "primitives.ArmAngleResult": ...
    @staticmethod
    def getBody(world) -> "primitives.PointResult": ...
    @staticmethod
    def getBodyPose(world) -> "primitives.BodyPoseResult": ...
    @staticmethod
    def getEyeGaze(world) -> "primitives.PointResult": ...
    @staticmethod
    def getEyes(world) -> "primitives.PairResult": ...
    @staticmethod
    def getFaces(world) -> "primitives.PointsResult": ...
    @staticmethod
    def getGripLocation(world, object_id: int = -1, options: Optional[PrimitiveOptions] = None) -> "primitives.PointResult": ...
    @staticmethod
    def getHands(world) -> "primitives.PairResult": ...
    @staticmethod
    def getHead(world) -> "primitives.PointResult": ...
    @staticmethod
    def getHeadGaze(world, plane: Optional[Plane] = None, on_table: bool = False,
                    options: Optional[PrimitiveOptions] = None) -> "primitives.PointResult": ...
    @staticmethod
    def getObjects(world, region: Optional[Region] = None) -> "primitives.TableObjectsResult": ...
    @staticmethod
    def getObjectTableDistance(world, location_in_world: ArrayLike, options: Optional[PrimitiveOptions] = None) -> "primitives.DistanceResult": ...
    @staticmethod
    def getSoundDirection(world, threshold_db: Optional[float] = None, options: Optional[PrimitiveOptions] = None) -> "primitives.SoundDirectionResult": ...
    @staticmethod
    def identifyFace(world) -> "primitives.IdResult": ...
    @staticmethod
    def identifyFaceExpression(world) -> "primitives.IdResult": ...
    @staticmethod
    def identifyObject(world, location_in_world: ArrayLike, options: Optional[PrimitiveOptions] = None) -> "primitives.IdResult": ...
    @staticmethod
    def identifyTrajectory(world, options: Optional[PrimitiveOptions] = None) -> "primitives.TrajectoryResult": ...
    @staticmethod
    def identifyVoice(world) -> "primitives.IdResult": ...
    @staticmethod
    def recognizeSpeech(world) -> "primitives.SpeechResult": ...
    @staticmethod
    def trackFace(world) -> "primitives.PointResult": ...
    @staticmethod
    def trackHand(world, hand: str = "right") -> "primitives.HandTrackResult": ...
    @staticmethod
    def trackObject(world, object_id: int) -> "primitives.PointResult": ...
    @staticmethod
    def sound_side(horizontal_rad: float, middle_half_width_rad: float = ...) -> str: ...
    @staticmethod
    def arm_angles(joints_in_world: ArrayLike, up_in_world: ArrayLike = ...) -> "primitives.ArmAngleResult": ...

    # What the primitives return (report 001's F1-F25 as typed records); encode() gives the
    # published message's numbers (docs/primitives.md).
    class _Result:
        success: bool
        timestamp_s: float
        def encode(self) -> np.ndarray: ...
    class PointResult(_Result):
        value: np.ndarray
    class PairResult(_Result):
        left: np.ndarray
        right: np.ndarray
    class PointsResult(_Result):
        ids: List[int]
        points: List[np.ndarray]
    class BodyPoseResult(_Result):
        joints_in_world: np.ndarray
    class HandTrackResult(_Result):
        position: np.ndarray
        trajectory: np.ndarray
    class IdResult(_Result):
        id: int
    class MutualGazeResult(_Result):
        angle_to_robot_rad: float
        mutual_gaze: bool
    class ArmAngleResult(_Result):
        left_azimuth_rad: float
        left_elevation_rad: float
        right_azimuth_rad: float
        right_elevation_rad: float
    class TableObjectsResult(_Result):
        left: Optional[TrackedObject]
        right: Optional[TrackedObject]
    class DistanceResult(_Result):
        distance_m: float
    class SoundDirectionResult(_Result):
        horizontal_rad: float
        vertical_rad: float
        side: str
    class SpeechResult(_Result):
        id: int
        text: str
    class TrajectoryResult(_Result):
        waving: bool

"""rigsense.draw: what the kernels found, drawn on numpy BGR images with OpenCV (issue 28, part 2).

Image helpers (each draws on ``image``, a C-contiguous ``(H, W, 3)`` uint8 BGR array, in place and
returns it):

- :func:`draw_faces` — face boxes with their ids and confidences;
- :func:`draw_landmarks` — the 68 landmarks (or any point set), optionally joined as face contours;
- :func:`draw_eyes` — eye centres (crosses) and iris radii (circles);
- :func:`draw_gaze` — gaze rays from the eye centres, from gaze angles or 3-D directions;
- :func:`draw_head_pose_axes` — the head frame's axes, ``K (R e_i L + t)``;
- :func:`draw_skeleton` — the project's joint sets (``'upper_body'``, ``'blazepose'``, the Kinects'),
  2-D keypoints with confidence or 3-D joints projected with ``K`` and a pose;
- :func:`draw_objects` — table object tracks with their ids;
- :func:`draw_extracted` — rows of ``rigsense-extract``'s table, as its ``--annotate`` draws them.

:func:`draw_rig` draws the rig in 3-D with matplotlib: every sensor's frustum, optionally the table
and skeletons, and returns the ``Figure``. :func:`project` is the pinhole projection they share.

Poses are named target first (docs/CONVENTIONS.md): ``cam_from_head`` maps head coordinates into
the camera's. A pose argument takes a ``rigsense.geometry.RigidTransform``, a 4 x 4 matrix or an
``(R, t)`` pair. Colours are BGR tuples; ``thickness=None`` scales with the image (1 px per 640 px
of width). A wrong shape raises ``ValueError`` naming the argument. The C++ extractor's
``--annotate`` (src/apps/extract/annotate.cpp) draws the same way (colours, 5 cm axes, gaze rays).
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "BONES", "project", "direction_from_angles", "draw_faces", "draw_landmarks", "draw_eyes", "draw_gaze",
    "draw_head_pose_axes", "draw_skeleton", "draw_objects", "draw_extracted", "draw_rig",
]

# --- joint sets: bones as pairs of joint names -------------------------------------------------------

_ARMS_V1 = [("ShoulderLeft", "ElbowLeft"), ("ElbowLeft", "WristLeft"), ("WristLeft", "HandLeft"),
            ("ShoulderRight", "ElbowRight"), ("ElbowRight", "WristRight"), ("WristRight", "HandRight")]
_LEGS_V1 = [("HipLeft", "KneeLeft"), ("KneeLeft", "AnkleLeft"), ("AnkleLeft", "FootLeft"),
            ("HipRight", "KneeRight"), ("KneeRight", "AnkleRight"), ("AnkleRight", "FootRight")]
_BONE_NAMES = {
    "upper_body": [("ShoulderCenter", "Head"), ("ShoulderCenter", "ShoulderLeft"),
                   ("ShoulderCenter", "ShoulderRight")] + _ARMS_V1,
    "kinect_v1": [("HipCenter", "Spine"), ("Spine", "ShoulderCenter"), ("ShoulderCenter", "Head"),
                  ("ShoulderCenter", "ShoulderLeft"), ("ShoulderCenter", "ShoulderRight"),
                  ("HipCenter", "HipLeft"), ("HipCenter", "HipRight")] + _ARMS_V1 + _LEGS_V1,
    "kinect_v2": [("SpineBase", "SpineMid"), ("SpineMid", "SpineShoulder"), ("SpineShoulder", "Neck"),
                  ("Neck", "Head"), ("SpineShoulder", "ShoulderLeft"), ("SpineShoulder", "ShoulderRight"),
                  ("SpineBase", "HipLeft"), ("SpineBase", "HipRight"), ("HandLeft", "HandTipLeft"),
                  ("WristLeft", "ThumbLeft"), ("HandRight", "HandTipRight"), ("WristRight", "ThumbRight")]
    + _ARMS_V1 + _LEGS_V1,
    "azure_kinect": [("PELVIS", "SPINE_NAVEL"), ("SPINE_NAVEL", "SPINE_CHEST"), ("SPINE_CHEST", "NECK"),
                     ("NECK", "HEAD"), ("HEAD", "NOSE"), ("NOSE", "EYE_LEFT"), ("EYE_LEFT", "EAR_LEFT"),
                     ("NOSE", "EYE_RIGHT"), ("EYE_RIGHT", "EAR_RIGHT")]
    + [(a.replace("#", s), b.replace("#", s)) for s in ("LEFT", "RIGHT") for a, b in (
        ("SPINE_CHEST", "CLAVICLE_#"), ("CLAVICLE_#", "SHOULDER_#"), ("SHOULDER_#", "ELBOW_#"),
        ("ELBOW_#", "WRIST_#"), ("WRIST_#", "HAND_#"), ("HAND_#", "HANDTIP_#"), ("WRIST_#", "THUMB_#"),
        ("PELVIS", "HIP_#"), ("HIP_#", "KNEE_#"), ("KNEE_#", "ANKLE_#"), ("ANKLE_#", "FOOT_#"))],
}
# BlazePose's 33 keypoints (rigsense.body.pose_keypoint_names()), MediaPipe's POSE_CONNECTIONS.
_BLAZEPOSE = [(0, 1), (1, 2), (2, 3), (3, 7), (0, 4), (4, 5), (5, 6), (6, 8), (9, 10), (11, 12), (11, 13),
              (13, 15), (15, 17), (15, 19), (15, 21), (17, 19), (12, 14), (14, 16), (16, 18), (16, 20),
              (16, 22), (18, 20), (11, 23), (12, 24), (23, 24), (23, 25), (24, 26), (25, 27), (26, 28),
              (27, 29), (28, 30), (29, 31), (30, 32), (27, 31), (28, 32)]


def _bones():
    from . import body

    bones = {"blazepose": list(_BLAZEPOSE)}
    for name, pairs in _BONE_NAMES.items():
        names = body.joint_names(name)
        bones[name] = [(names.index(a), names.index(b)) for a, b in pairs]
    return bones


BONES = _bones()
"""{joint set: [(joint index, joint index), ...]}: the bones :func:`draw_skeleton` draws.

Joint sets: ``'upper_body'`` (10 joints), ``'kinect_v1'`` (20), ``'kinect_v2'`` (25),
``'azure_kinect'`` (32) in the order of ``rigsense.body.joint_names``; ``'blazepose'`` (33) in the
order of ``rigsense.body.pose_keypoint_names()`` (``PoseEstimator``'s keypoints)."""
_JOINT_COUNTS = {"blazepose": 33, **{name: 1 + max(max(p) for p in pairs) for name, pairs in BONES.items()
                                     if name != "blazepose"}}

# The contours of rigsense's 68-point FG-NET layout (include/rigsense/face/landmarks.hpp, not
# iBUG 300-W): the jaw 0-14 and the nose 37-45 open; the brows 15-20, 21-26, the eyes 27-30,
# 32-35 and the lips 48-59 (outer), 60-65 (inner) closed. 31, 36 (pupils), 46, 47 (nostrils), 66
# (the mouth's centre) and 67 (the nose tip) are dots only.
_LANDMARK_CONTOURS = [(0, 15, False), (15, 21, True), (21, 27, True), (27, 31, True), (32, 36, True),
                      (37, 46, False), (48, 60, True), (60, 66, True)]

# --- argument checks -----------------------------------------------------------------------------------


def _image(image):
    if not isinstance(image, np.ndarray):
        raise ValueError(f"image: must be a numpy array (H, W, 3) uint8 BGR, got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"image: must have shape (H, W, 3) and dtype uint8 (BGR), got shape {image.shape} "
                         f"dtype {image.dtype}")
    if not image.flags.c_contiguous or not image.flags.writeable:
        raise ValueError("image: must be C-contiguous and writeable to be drawn on in place "
                         "(np.ascontiguousarray(image) first)")
    return image


def _thickness(image, thickness):
    if thickness is None:
        return max(1, int(round(image.shape[1] / 640)))
    if int(thickness) < 1:
        raise ValueError(f"thickness: must be >= 1, got {thickness}")
    return int(thickness)


def _colour(colour, name="colour"):
    c = tuple(float(v) for v in np.asarray(colour, dtype=np.float64).ravel())
    if len(c) != 3:
        raise ValueError(f"{name}: must be a BGR triple, got {colour!r}")
    return c


def _points(values, name, k, allow_single=True):
    """(N, k) float64 from (N, k), (N, 1, k) or, where allowed, (k,)."""
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 3 and a.shape[1] == 1:
        a = a[:, 0, :]
    if allow_single and a.ndim == 1 and a.shape[0] in (k if isinstance(k, tuple) else (k,)):
        a = a[None, :]
    ks = k if isinstance(k, tuple) else (k,)
    if a.ndim != 2 or a.shape[1] not in ks:
        shapes = " or ".join(f"(N, {kk})" for kk in ks)
        raise ValueError(f"{name}: must have shape {shapes}, got {np.shape(values)}")
    return a


def _per_item(values, n, name):
    """A scalar or (n,) sequence as (n,) float64, None as None."""
    if values is None:
        return None
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 0:
        return np.full(n, float(a))
    a = a.ravel() if a.ndim == 2 and 1 in a.shape else a
    if a.shape != (n,):
        raise ValueError(f"{name}: must have shape ({n},) (one per item) or be a scalar, got {np.shape(values)}")
    return a


def _K(K, name="K"):
    if hasattr(K, "K"):  # a PinholeCamera
        K = K.K
    a = np.asarray(K, dtype=np.float64)
    if a.shape != (3, 3):
        raise ValueError(f"{name}: must have shape (3, 3), got {np.shape(K)}")
    return a


def _rotation(R, name="R"):
    a = np.asarray(R, dtype=np.float64)
    if a.shape == (3,):  # a rotation vector (axis * angle)
        import cv2

        a = cv2.Rodrigues(a.reshape(3, 1))[0]
    if a.shape != (3, 3):
        raise ValueError(f"{name}: must have shape (3, 3) (a rotation matrix) or (3,) (a rotation vector), "
                         f"got {np.shape(R)}")
    return a


def _transform(pose, name):
    """(R, t) of a RigidTransform, a 4 x 4 matrix or an (R, t) pair; identity for None."""
    if pose is None:
        return np.eye(3), np.zeros(3)
    if hasattr(pose, "R") and hasattr(pose, "t"):
        return np.asarray(pose.R, dtype=np.float64), np.asarray(pose.t, dtype=np.float64).ravel()
    if isinstance(pose, (tuple, list)) and len(pose) == 2:
        t = np.asarray(pose[1], dtype=np.float64).ravel()
        if t.shape != (3,):
            raise ValueError(f"{name}: t must have shape (3,), got {np.shape(pose[1])}")
        return _rotation(pose[0], name), t
    m = np.asarray(pose, dtype=np.float64)
    if m.shape not in ((4, 4), (3, 4)):
        raise ValueError(f"{name}: must be a RigidTransform, a (4, 4) or (3, 4) matrix or an (R, t) pair, "
                         f"got shape {m.shape}")
    return m[:3, :3], m[:3, 3].copy()


def project(points, K, cam_from_points=None):
    """Pixels (N, 2) of 3-D points (N, 3): ``K (R x + t)`` with ``cam_from_points = (R, t)``.

    Points at or behind the camera (z <= 1e-6 after the pose) and non-finite points give NaN rows.
    """
    return _project(points, K, cam_from_points)


def _project(points, K, pose, points_name="points", pose_name="cam_from_points"):
    p = _points(points, points_name, 3)
    R, t = _transform(pose, pose_name)
    x = p @ R.T + t
    k = _K(K)
    out = np.full((len(x), 2), np.nan)
    ok = np.all(np.isfinite(x), axis=1) & (x[:, 2] > 1e-6)
    h = x[ok] @ k.T
    out[ok] = h[:, :2] / h[:, 2:3]
    return out


def _round(x):
    """Half away from zero, as C++'s std::lround (the extractor's annotate.cpp), not Python's half-even."""
    x = float(x)
    return int(np.sign(x) * np.floor(abs(x) + 0.5))


def _pt(p):
    return _round(p[0]), _round(p[1])


def _drawable(p):
    return bool(np.all(np.isfinite(p)) and np.all(np.abs(p) < 1e6))


# --- image helpers --------------------------------------------------------------------------------------


def draw_faces(image, boxes, ids=None, confidences=None, labels=None, colour=(255, 200, 0), thickness=None,
               font_scale=None):
    """Face boxes with ``id <id>  <confidence>`` written above each.

    Parameters
    ----------
    boxes : (N, 4) x, y, width, height in pixels, or a sequence of ``rigsense.face.FaceDetection``
        (their ``box`` and ``confidence``)
    ids : optional (N,) ints (e.g. the extractor's ``face_id``)
    confidences : optional (N,) floats
    labels : optional (N,) strings written instead of the id and confidence
    """
    import cv2

    _image(image)
    items = list(boxes) if not isinstance(boxes, np.ndarray) else None
    if items is not None and items and hasattr(items[0], "box"):
        if confidences is None:
            confidences = [float(getattr(b, "confidence", np.nan)) for b in items]
        boxes = [tuple(b.box) if not callable(b.box) else tuple(b.box()) for b in items]
    b = _points(boxes, "boxes", 4) if len(np.asarray(boxes, dtype=np.float64).ravel()) else np.zeros((0, 4))
    n = len(b)
    if ids is not None and np.shape(ids) != (n,):
        raise ValueError(f"ids: must have shape ({n},) (one per box), got {np.shape(ids)}")
    conf = _per_item(confidences, n, "confidences")
    if labels is not None and len(labels) != n:
        raise ValueError(f"labels: must have {n} entries (one per box), got {len(labels)}")
    th = _thickness(image, thickness)
    c = _colour(colour)
    scale = 0.4 * th if font_scale is None else float(font_scale)
    for i, (x, y, w, h) in enumerate(b):
        if not _drawable((x, y, w, h)):
            continue
        cv2.rectangle(image, _pt((x, y)), _pt((x + w - 1, y + h - 1)), c, th)  # as cv::Rect: w pixels wide
        if labels is not None:
            text = str(labels[i])
        else:
            parts = [] if ids is None else [f"id {int(ids[i])}"]
            if conf is not None and np.isfinite(conf[i]):
                parts.append(f"{conf[i]:.2f}")
            text = "  ".join(parts)
        if text:
            cv2.putText(image, text, (_round(x), max(12, _round(y) - 4)), cv2.FONT_HERSHEY_SIMPLEX, scale, c, th)
    return image


def draw_landmarks(image, landmarks, colour=(0, 255, 0), radius=None, connect=False, thickness=None):
    """Landmarks as filled dots: ``(68, 2)`` for one face, ``(F, 68, 2)`` for several (any point count).

    ``connect=True`` (68 points only) also joins them as the contours of the FG-NET layout that
    ``rigsense.face.LandmarkDetector`` and the extractor's ``x_*``, ``y_*`` use (jaw, brows, eyes,
    nose, lips). NaN points are skipped.
    """
    import cv2

    _image(image)
    a = np.asarray(landmarks, dtype=np.float64)
    faces = a if a.ndim == 3 and a.shape[-1] == 2 and a.shape[1] != 1 else _points(a, "landmarks", 2)[None]
    if faces.ndim != 3 or faces.shape[-1] != 2:
        raise ValueError(f"landmarks: must have shape (N, 2) or (F, N, 2), got {np.shape(landmarks)}")
    th = _thickness(image, thickness)
    c = _colour(colour)
    r = th + 1 if radius is None else int(radius)
    for face in faces:
        if connect:
            if len(face) != 68:
                raise ValueError(f"landmarks: connect=True needs 68 points per face, got {len(face)}")
            for start, stop, closed in _LANDMARK_CONTOURS:
                seg = face[start:stop]
                if np.all(np.isfinite(seg)):
                    cv2.polylines(image, [np.round(seg).astype(np.int32).reshape(-1, 1, 2)], closed, c, th,
                                  cv2.LINE_AA)
        for p in face:
            if _drawable(p):
                cv2.circle(image, _pt(p), r, c, cv2.FILLED)
    return image


def draw_eyes(image, centres, radii=None, colour=(0, 0, 255), thickness=None, marker_size=None):
    """Eye centres as crosses and, with ``radii``, the iris as a circle of that radius.

    Parameters
    ----------
    centres : (N, 2) pixels (e.g. ``[[eye_left_x, eye_left_y], [eye_right_x, eye_right_y]]``)
    radii : optional (N,) pixels or one radius for all
    """
    import cv2

    _image(image)
    p = _points(centres, "centres", 2)
    r = _per_item(radii, len(p), "radii")
    th = _thickness(image, thickness)
    c = _colour(colour)
    size = 6 * th if marker_size is None else int(marker_size)
    for i, centre in enumerate(p):
        if not _drawable(centre):
            continue
        if r is not None and np.isfinite(r[i]) and r[i] > 0:
            cv2.circle(image, _pt(centre), max(2, _round(r[i])), c, th, cv2.LINE_AA)
        cv2.drawMarker(image, _pt(centre), c, cv2.MARKER_CROSS, size, th)
    return image


def direction_from_angles(angles_rad):
    """Unit gaze directions (N, 3) in the camera frame from ``(yaw, pitch)`` (N, 2) radians.

    The extractor's convention (include/rigsense/face/face_extractor.hpp): yaw = atan2(-x, -z),
    > 0 towards the image's left, 0 straight into the camera; pitch = asin(y), > 0 down.
    """
    a = _points(angles_rad, "angles_rad", 2)
    yaw, pitch = a[:, 0], a[:, 1]
    return np.c_[-np.cos(pitch) * np.sin(yaw), np.sin(pitch), -np.cos(pitch) * np.cos(yaw)]



def draw_gaze(image, eyes, directions=None, angles_rad=None, K=None, cam_from_world=None, length_m=0.1,
              length_px=None, colour=(0, 255, 255), thickness=None):
    """Gaze rays from the eye centres, as arrows.

    Parameters
    ----------
    eyes : (N, 3) eye centres in metres (in the camera frame, or the world's with ``cam_from_world``)
        projected with ``K``; or (N, 2) eye centres in pixels
    directions : (N, 3) gaze directions (the same frame as 3-D eyes; the camera's for 2-D eyes), or
    angles_rad : (N, 2) yaw, pitch in the camera frame (:func:`direction_from_angles`'s convention)
    K : (3, 3) camera matrix; needed for 3-D eyes
    length_m : the ray's length in 3-D: the arrow runs from ``K eye`` to ``K (eye + length_m d)``
    length_px : for 2-D eyes: the arrow is the direction's image-plane part ``(d_x, d_y)`` times
        this (default 100 px, as the extractor's 0.6 box widths); a gaze into the camera is a dot
    """
    import cv2

    _image(image)
    if (directions is None) == (angles_rad is None):
        raise ValueError("directions: give either directions (N, 3) or angles_rad (N, 2)")
    e = _points(eyes, "eyes", (2, 3))
    if angles_rad is not None:
        d = direction_from_angles(angles_rad)
        if cam_from_world is not None:  # angles are in the camera frame: take the rays there
            R, _ = _transform(cam_from_world, "cam_from_world")
            d = d @ R  # R^T d per row: the direction in the eyes' (world) frame
        name = "angles_rad"
    else:
        d = _points(directions, "directions", 3)
        name = "directions"
    if len(d) == 1 and len(e) > 1:
        d = np.repeat(d, len(e), axis=0)
    if len(d) != len(e):
        raise ValueError(f"{name}: must have one row per eye ({len(e)}) or one row, got {len(d)}")
    th = _thickness(image, thickness)
    c = _colour(colour)
    if e.shape[1] == 3:
        if K is None:
            raise ValueError("K: is needed to project 3-D eyes (or give eyes in pixels, (N, 2))")
        start = _project(e, K, cam_from_world, "eyes", "cam_from_world")
        norm = np.linalg.norm(d, axis=1, keepdims=True)
        end = _project(e + float(length_m) * d / np.where(norm > 0, norm, 1), K, cam_from_world, "eyes",
                       "cam_from_world")
    else:
        if cam_from_world is not None and directions is not None:
            R, _ = _transform(cam_from_world, "cam_from_world")
            d = d @ R.T
        start = e
        end = e + (100.0 if length_px is None else float(length_px)) * d[:, :2]
    for s, t in zip(start, end):
        if not (_drawable(s) and _drawable(t)):
            continue
        if _pt(s) == _pt(t):
            cv2.circle(image, _pt(s), th + 1, c, cv2.FILLED)
        else:
            cv2.arrowedLine(image, _pt(s), _pt(t), c, th + 1, cv2.LINE_AA, 0, 0.15)
    return image


def draw_head_pose_axes(image, R, t, K, length_m=0.05, colours=((0, 0, 255), (0, 255, 0), (255, 0, 0)),
                        thickness=None):
    """The head frame's x, y, z axes (red, green, blue) at the head's origin.

    ``R`` (3, 3) or a rotation vector (3,), ``t`` (3,) metres: the pose ``cam_from_head`` (the head
    pose of ``rigsense.face.head_pose`` / the extractor's ``pose_R*``, ``pose_T*``). Axis i runs from
    ``K t`` to ``K (R e_i length_m + t)``. Nothing is drawn for an origin behind the camera.
    """
    import cv2

    _image(image)
    Rm = _rotation(R, "R")
    tv = np.asarray(t, dtype=np.float64).ravel()
    if tv.shape != (3,):
        raise ValueError(f"t: must have shape (3,), got {np.shape(t)}")
    k = _K(K)
    if len(colours) != 3:
        raise ValueError(f"colours: must hold 3 BGR triples (x, y, z), got {len(colours)}")
    th = _thickness(image, thickness)
    points = np.vstack([tv, tv + float(length_m) * Rm.T])  # rows: origin, origin + L R e_i
    px = project(points, k)
    for axis in range(3):
        if _drawable(px[0]) and _drawable(px[axis + 1]):
            cv2.line(image, _pt(px[0]), _pt(px[axis + 1]), _colour(colours[axis], "colours"), th + 1, cv2.LINE_AA)
    return image


def _joint_set(joint_set, n):
    if joint_set is None:
        matches = [name for name, count in _JOINT_COUNTS.items() if count == n]
        if not matches:
            raise ValueError(f"joints: {n} joints match no joint set ({_JOINT_COUNTS}); name joint_set")
        return matches[0]
    if joint_set not in BONES:
        raise ValueError(f"joint_set: must be one of {sorted(BONES)}, got {joint_set!r}")
    if _JOINT_COUNTS[joint_set] != n:
        raise ValueError(f"joints: must have {_JOINT_COUNTS[joint_set]} rows for joint_set {joint_set!r}, got {n}")
    return joint_set


def draw_skeleton(image, joints, joint_set=None, K=None, cam_from_joints=None, confidence=None,
                  min_confidence=0.5, colour=(255, 128, 0), joint_colour=(0, 200, 255), label=None,
                  thickness=None):
    """A skeleton's bones and joints (:data:`BONES`).

    Parameters
    ----------
    joints : with ``K``: (J, 3) joints in metres (the camera frame, or another with
        ``cam_from_joints``, e.g. a Kinect's skeleton with ``cam_from_sensor``), projected. Without:
        (J, 2) pixels or (J, 3) x, y, confidence (``DetectedPerson.keypoints``); a
        ``rigsense.body.DetectedPerson`` is taken as its keypoints
    joint_set : 'upper_body' | 'blazepose' | 'kinect_v1' | 'kinect_v2' | 'azure_kinect'; None:
        the set with J joints (10 upper body, 33 BlazePose, 20 / 25 / 32 the Kinects)
    confidence : optional (J,) per joint; joints below ``min_confidence`` and NaN joints are left
        out with their bones
    label : optional text (e.g. a person id) written at the first drawn joint
    """
    import cv2

    _image(image)
    if hasattr(joints, "keypoints"):
        joints = np.asarray(joints.keypoints)
        joint_set = joint_set or "blazepose"
    a = np.asarray(joints, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError(f"joints: must have shape (J, 2) pixels, (J, 3) x, y, confidence or (J, 3) metres "
                         f"with K, got {np.shape(joints)}")
    name = _joint_set(joint_set, len(a))
    conf = _per_item(confidence, len(a), "confidence")
    if K is not None:
        if a.shape[1] != 3:
            raise ValueError(f"joints: must have shape (J, 3) metres to be projected with K, got {a.shape}")
        px = _project(a, K, cam_from_joints, "joints", "cam_from_joints")
    else:
        px = a[:, :2]
        if a.shape[1] == 3 and conf is None:
            conf = a[:, 2]
    ok = np.all(np.isfinite(px), axis=1) & np.all(np.abs(np.nan_to_num(px)) < 1e6, axis=1)
    if conf is not None:
        ok &= np.nan_to_num(conf, nan=-np.inf) >= min_confidence
    th = _thickness(image, thickness)
    c, jc = _colour(colour), _colour(joint_colour, "joint_colour")
    for i, j in BONES[name]:
        if ok[i] and ok[j]:
            cv2.line(image, _pt(px[i]), _pt(px[j]), c, th + 1, cv2.LINE_AA)
    for i in np.flatnonzero(ok):
        cv2.circle(image, _pt(px[i]), th + 2, jc, cv2.FILLED, cv2.LINE_AA)
    if label is not None and ok.any():
        top = px[ok][np.argmin(px[ok][:, 1])]
        cv2.putText(image, str(label), (int(round(top[0])) + 6, int(round(top[1])) - 6), cv2.FONT_HERSHEY_SIMPLEX,
                    0.5 * th, c, th, cv2.LINE_AA)
    return image


def _id_colour(i):
    """A fixed bright BGR colour per id."""
    import colorsys

    r, g, b = colorsys.hsv_to_rgb((int(i) * 0.618034) % 1.0, 0.9, 1.0)
    return (255 * b, 255 * g, 255 * r)


def draw_objects(image, positions, ids=None, K=None, cam_from_world=None, boxes=None, colour=None, radius=None,
                 thickness=None):
    """Table objects: a ring at each position with ``#<id>`` beside it (a colour per id).

    Parameters
    ----------
    positions : (N, 2) pixels (``TableFrame.centres``) or, with ``K``, (N, 3) metres (the camera
        frame, or the world's with ``cam_from_world``), projected
    ids : optional (N,) track ids (``TableFrame.ids``)
    boxes : optional (N, 4) x, y, width, height pixels drawn as rectangles
    colour : one BGR colour for all; None: a colour per id
    """
    import cv2

    _image(image)
    p = _points(positions, "positions", (2, 3)) if np.size(positions) else np.zeros((0, 2))
    n = len(p)
    if ids is not None and np.shape(ids) != (n,):
        raise ValueError(f"ids: must have shape ({n},) (one per position), got {np.shape(ids)}")
    if p.shape[1] == 3:
        if K is None:
            raise ValueError("K: is needed to project 3-D positions (or give positions in pixels, (N, 2))")
        px = _project(p, K, cam_from_world, "positions", "cam_from_world")
    else:
        px = p
    b = None if boxes is None else _points(boxes, "boxes", 4)
    if b is not None and len(b) != n:
        raise ValueError(f"boxes: must have shape ({n}, 4) (one per position), got {np.shape(boxes)}")
    th = _thickness(image, thickness)
    r = 8 * th if radius is None else int(radius)
    for k in range(n):
        c = _colour(colour) if colour is not None else _id_colour(ids[k] if ids is not None else k)
        if b is not None and _drawable(b[k]):
            x, y, w, h = b[k]
            cv2.rectangle(image, _pt((x, y)), _pt((x + w - 1, y + h - 1)), c, th)  # as cv::Rect: w pixels wide
        if not _drawable(px[k]):
            continue
        cv2.circle(image, _pt(px[k]), r, c, th + 1, cv2.LINE_AA)
        cv2.circle(image, _pt(px[k]), th + 1, c, cv2.FILLED)
        if ids is not None:
            cv2.putText(image, f"#{int(ids[k])}", (int(round(px[k][0])) + r + 2, int(round(px[k][1])) + 4),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.45 * th, c, th, cv2.LINE_AA)
    return image


def _value(row, name):
    try:
        v = row[name]
    except (KeyError, IndexError, TypeError):
        return np.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def draw_extracted(image, rows, K=None, thickness=None):
    """One frame's rows of ``rigsense-extract``'s table (docs/extract.md, "Columns") drawn as its
    ``--annotate`` does: the box with ``id``, confidence and stage (red when ``success`` is 0), the 68
    landmarks, the head-pose axes (``pose_R*``, ``pose_T*``, 5 cm), the eye centres with their iris
    radius and the gaze rays (``gaze_cam_*``'s image-plane part, 0.6 box widths long).

    Parameters
    ----------
    rows : one row or a sequence of rows (the frame's faces, and with ``--body`` its people from
        ``<name>.bodies.csv``: a row with ``person_id`` is drawn as a skeleton labelled "person N"):
        mappings from column name to value, as ``csv.DictReader`` or ``json.loads`` of a JSON lines
        row give them (strings are converted; absent columns, e.g. left out by ``--columns``, are
        not drawn)
    K : (3, 3) the camera matrix the extractor used; None: its guess, fx = fy = 500 · width / 640,
        the centre at the image's centre
    """
    _image(image)
    if hasattr(rows, "keys"):
        rows = [rows]
    h, w = image.shape[:2]
    if K is None:
        f = 500.0 * w / 640.0
        K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    k = _K(K)
    th = _thickness(image, thickness)
    for row in rows:
        if not hasattr(row, "keys"):
            raise ValueError(f"rows: must be a mapping of column names (or a sequence of them), got "
                             f"{type(row).__name__}")
    # The bodies first, under the faces, as --annotate draws them.
    for row in rows:
        if "person_id" in row and _value(row, "person_id") >= 0:
            from .body import pose_keypoint_names
            keypoints = np.array([[_value(row, f"{n}_{c}") for c in ("x", "y", "confidence")]
                                  for n in pose_keypoint_names()])
            draw_skeleton(image, keypoints, joint_set="blazepose", label=f"person {int(_value(row, 'person_id'))}",
                          thickness=th)
    for row in rows:
        if "person_id" in row:
            continue
        face_id = _value(row, "face_id")
        if not face_id >= 0:
            continue
        ok = _value(row, "success") == 1
        box = [_value(row, f"box_{c}") for c in "xywh"]
        if np.all(np.isfinite(box)):
            confidence, stage = _value(row, "confidence"), row.get("stage", "") if hasattr(row, "get") else ""
            label = "  ".join([f"id {int(face_id)}"] + ([f"{confidence:.2f}"] if np.isfinite(confidence) else [])
                              + ([str(stage)] if stage else []))
            draw_faces(image, [box], labels=[label], colour=(255, 200, 0) if ok else (0, 0, 255), thickness=th)
        if not ok:
            continue
        landmarks = np.array([[_value(row, f"x_{i}"), _value(row, f"y_{i}")] for i in range(68)])
        draw_landmarks(image, landmarks, thickness=th)
        rvec = np.array([_value(row, f"pose_R{c}") for c in "xyz"])
        t = np.array([_value(row, f"pose_T{c}") for c in "xyz"])
        if _value(row, "pose_success") == 1 and np.all(np.isfinite(rvec)) and np.all(np.isfinite(t)):
            draw_head_pose_axes(image, rvec, t, k, thickness=th)
        gaze = np.array([_value(row, f"gaze_cam_{c}") for c in "xyz"])
        for side in ("left", "right"):
            centre = np.array([_value(row, f"eye_{side}_x"), _value(row, f"eye_{side}_y")])
            if _value(row, f"eye_{side}_success") == 0 or not np.all(np.isfinite(centre)):
                continue
            radius = _value(row, f"eye_{side}_radius_px")
            draw_eyes(image, [centre], radii=None if not np.isfinite(radius) else max(2.0, radius), thickness=th)
            if _value(row, "gaze_success") == 1 and np.all(np.isfinite(gaze)) and np.isfinite(box[2]):
                draw_gaze(image, [centre], directions=gaze, length_px=0.6 * box[2], thickness=th)
    return image


# --- the rig in 3-D ------------------------------------------------------------------------------------

# up -> the world axes drawn as the plot's x, y, z (right-handed) and the sign of the vertical one.
_UP = {"y": (2, 0, 1, 1.0), "-y": (0, 2, 1, -1.0), "z": (0, 1, 2, 1.0), "-z": (1, 0, 2, -1.0)}


def _frustum_corners(sensor, depth_m):
    camera = sensor.colour
    K = np.asarray(camera.K, dtype=np.float64)
    w, h = float(camera.width), float(camera.height)
    if w <= 0 or h <= 0:  # no image size in the rig file: a 4:3 frustum around the principal point
        w, h = 2 * K[0, 2] + 1, 2 * K[1, 2] + 1
    corners = np.array([[-0.5, -0.5, 1], [w - 0.5, -0.5, 1], [w - 0.5, h - 0.5, 1], [-0.5, h - 0.5, 1]])
    rays = corners @ np.linalg.inv(K).T
    return depth_m * rays / rays[:, 2:3]


def draw_rig(rig, table=None, skeletons=None, joint_set=None, depth_m=0.3, up="y", ax=None, title=None,
             path=None):
    """The rig's sensors as frusta in the world frame, in 3-D with matplotlib; returns the Figure.

    Parameters
    ----------
    rig : a ``rigsense.geometry.Rig`` (``session.rig``, ``load_rig(...)``, ``rig_from_dream(...)``)
        or a rig file's path
    table : optional (N, 3) corners of the table top in the world frame (a filled polygon)
    skeletons : optional (J, 3) joints in the world frame, or a sequence of them (:data:`BONES`)
    depth_m : the frusta's depth (the image plane drawn at this distance from each sensor)
    up : the world axis drawn up: 'y' (the Kinect-style world of the simulator), '-y', 'z', '-z'
    ax : an existing 3-D Axes to draw into

    One ``Line3DCollection`` per sensor, its label the sensor's id, with the id written at the
    sensor's centre; the table is a ``Poly3DCollection`` labelled 'table'; each skeleton one
    ``Line3DCollection`` labelled 'skeleton <k>'.
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    if isinstance(rig, (str,)) or hasattr(rig, "__fspath__"):
        from .geometry import load_rig

        rig = load_rig(str(rig))
    if not hasattr(rig, "sensors"):
        raise ValueError(f"rig: must be a rigsense.geometry.Rig or a rig file's path, got {type(rig).__name__}")
    if up not in _UP:
        raise ValueError(f"up: must be one of {sorted(_UP)}, got {up!r}")
    if not depth_m > 0:
        raise ValueError(f"depth_m: must be > 0, got {depth_m}")
    a0, a1, a2, sign = _UP[up]
    names = "xyz"

    def plot_coords(x):  # world (N, 3) -> plot axes (N, 3), right-handed, `up` upwards
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        return np.c_[x[:, a0], x[:, a1], sign * x[:, a2]]

    table_xyz = None if table is None else _points(table, "table", 3, allow_single=False)
    if table_xyz is not None and len(table_xyz) < 3:
        raise ValueError(f"table: needs at least 3 corners, got {len(table_xyz)}")
    people = []
    if skeletons is not None:
        s = np.asarray(skeletons, dtype=np.float64)
        s = s[None] if s.ndim == 2 else s
        if s.ndim != 3 or s.shape[2] != 3:
            raise ValueError(f"skeletons: must have shape (J, 3) or (P, J, 3), got {np.shape(skeletons)}")
        people = [(k, p, _joint_set(joint_set, len(p))) for k, p in enumerate(s)]

    if ax is None:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    everything = []
    for index, sensor in enumerate(rig.sensors):
        R, t = _transform(sensor.world_from_sensor, "rig")
        corners = _frustum_corners(sensor, float(depth_m)) @ R.T + t
        segments = [[t, c] for c in corners] + [[corners[i], corners[(i + 1) % 4]] for i in range(4)]
        segments = [plot_coords(np.array(seg)) for seg in segments]
        colour = f"C{index % 10}"
        ax.add_collection3d(Line3DCollection(segments, colors=colour, linewidths=1.5, label=sensor.id))
        # the image's top edge thicker, so the frustum's up is visible
        ax.plot(*plot_coords(corners[[0, 1]]).T, color=colour, linewidth=3)
        apex = plot_coords(t)[0]
        ax.text(*apex, f" {sensor.id}", color=colour, fontsize=8)
        everything += [plot_coords(corners), plot_coords(t)]
    if table_xyz is not None:
        ax.add_collection3d(Poly3DCollection([plot_coords(table_xyz)], facecolors="burlywood", edgecolors="saddlebrown",
                                             alpha=0.5, label="table"))
        everything.append(plot_coords(table_xyz))
    for k, person, name in people:
        segments = [plot_coords(person[[i, j]]) for i, j in BONES[name]
                    if np.all(np.isfinite(person[[i, j]]))]
        ax.add_collection3d(Line3DCollection(segments, colors="k", linewidths=2, label=f"skeleton {k}"))
        finite = person[np.all(np.isfinite(person), axis=1)]
        if len(finite):
            ax.scatter(*plot_coords(finite).T, color="k", s=8)
            everything.append(plot_coords(finite))
    pts = np.vstack(everything) if everything else np.zeros((1, 3))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 0.1) * 1.05
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    try:
        ax.set_box_aspect((1, 1, 1), zoom=0.9)  # a little room for the axis labels
    except TypeError:  # matplotlib < 3.6: no zoom
        ax.set_box_aspect((1, 1, 1))
    labels = [names[a0], names[a1], ("-" if sign < 0 else "") + names[a2]]
    ax.set_xlabel(f"{labels[0]} (m)")
    ax.set_ylabel(f"{labels[1]} (m)")
    ax.set_zlabel(f"{labels[2]} (m)")
    ax.set_title(title if title is not None else f"rig, world frame '{getattr(rig, 'world_frame', '')}'")
    if path is not None:
        fig.savefig(path, dpi=100)
    return fig

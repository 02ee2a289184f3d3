"""Faces: detection, landmarks, head pose, camera selection, eye centres, gaze, LBP recognition."""
import math as _math

import numpy as _np

from ._face_frontend import *  # noqa: F401,F403  (issue 4: detection, landmarks, head pose, cameras)
from ._face_frontend import CameraSelector as _CameraSelectorOfLandmarks
from ._face_eyes import *  # noqa: F401,F403  (issue 5: eye centres, gaze, mutual gaze)
from ._face_lbp import *  # noqa: F401,F403  (issue 7: LBP, SVM, kNN, recognisers)

# Listed, not computed from the extensions, so help(rigsense.face) and `import *` show every class
# and a new binding that is not added here fails python/tests/test_module_all.py.
__all__ = [
    # _face_frontend: detection, landmarks, head pose, camera selection
    "CameraSelection", "CameraSelector", "CameraSelectorOptions", "CheckedFaceDetection", "CheckedFaceDetector",
    "CheckedFaceDetectorOptions", "FaceDetection", "FaceDetector", "FaceDetectorOptions", "FaceTracker",
    "FaceTrackerOptions",
    "FaceTrackerResult", "FrontalMeasure", "HeadPoseMethod", "HeadPoseResult", "LandmarkDetector",
    "MultiViewHeadPoseResult", "NEURAL_FACE_KEYPOINTS", "NeuralFaceDetection", "NeuralFaceDetector",
    "NeuralFaceDetectorOptions", "default_face_detection_model_dir", "detect_faces", "euler_from_rotation", "face_model_points", "head_pose",
    "head_pose_multi_view", "rotation_from_euler",
    # _face_eyes: eye centres, gaze, mutual gaze
    "ConvolutionMode", "DaugmanOptions", "EyeCentreResult", "ImprovedIdoOptions", "MutualGazeTracker", "PupilRefiner",
    "PupilRefinerGeometry", "PupilRefinerTrainingOptions", "TimmBarthOptions", "angle_to_target_deg",
    "calibrate_gaze", "eye_centre", "eye_centres_in_face", "eye_region_from_contour", "eye_region_from_corners",
    "eye_regions_from_face_box", "gaze_angles", "gaze_direction", "gaze_ray", "intersect_plane", "mutual_gaze",
    "pupil_displacement",
    # _face_lbp: LBP, SVM, kNN, recognisers
    "FaceAligner", "FaceRecognizer", "KnnClassifier", "SvmClassifier", "chi_square_distance",
    "histogram_intersection", "lbp", "lbp_histogram", "stratified_folds", "svm_cross_validation_accuracy",
    "svm_grid_search",
    # here
    "detection_confidence",
]


def _is_image(value) -> bool:
    """A uint8 grey (H, W) or BGR/BGRA (H, W, 3|4) array: an image, not (N, 2) landmarks."""
    return (isinstance(value, _np.ndarray) and value.dtype == _np.uint8 and
            (value.ndim == 2 or (value.ndim == 3 and value.shape[2] in (3, 4))))


def detection_confidence(score: float, options=None) -> float:
    """FaceDetector's confidence of a detection score (the cascade's level weight, as
    detect_faces returns it): 1 / (1 + exp(-(score - confidence_offset) / confidence_scale))."""
    o = options if options is not None else FaceDetectorOptions()  # noqa: F405
    z = (float(score) - o.confidence_offset) / o.confidence_scale
    return 1.0 / (1.0 + _math.exp(-max(min(z, 50.0), -50.0)))


class CameraSelector(_CameraSelectorOfLandmarks):
    """Best camera by face confidence score with hysteresis (report 001 §5.1.1).

    ``update({camera_id: view})`` takes, per camera, an image (uint8 grey or BGR: the face is
    detected with ``FaceDetector`` and its 68 landmarks fitted with ``landmark_detector``, by
    default ``LandmarkDetector.default()``), landmarks (N, 2), ``(landmarks, detection_confidence)``,
    or None (no face). For an image the largest face is used, with ``detection_confidence`` of its
    score.
    """

    def __init__(self, cameras, options=None, landmark_detector=None, detector_options=None):
        super().__init__(cameras, options)
        self._landmark_detector = landmark_detector
        self._detector_options = detector_options if detector_options is not None else FaceDetectorOptions()  # noqa: F405
        self._detector = None

    def _observe(self, image):
        """(landmarks, detection_confidence) of the largest face in `image`, or None."""
        if self._detector is None:
            self._detector = FaceDetector(self._detector_options)  # noqa: F405
        if self._landmark_detector is None:
            self._landmark_detector = LandmarkDetector.default()  # noqa: F405
        faces = self._detector.detect(image)
        if not faces:
            return None
        x, y, w, h, score = max(faces, key=lambda f: f[2] * f[3])
        return (self._landmark_detector.fit(image, (x, y, w, h)),
                detection_confidence(score, self._detector_options))

    def update(self, views):
        return super().update({camera: (self._observe(view) if _is_image(view) else view)
                               for camera, view in views.items()})


from . import _pickling  # noqa: E402  (results and models pickle)
_pickling.register_options(*_pickling.options_classes(globals()), PupilRefinerGeometry)
_pickling.register_saved_models({SvmClassifier: ".yml", KnnClassifier: ".yml", FaceRecognizer: ".yml",
                                 PupilRefiner: ".rsm"})

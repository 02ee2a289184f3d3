"""Faces: detection, landmarks, head pose, camera selection, eye centres, gaze, LBP recognition."""
from ._face_frontend import *  # noqa: F401,F403  (issue 4: detection, landmarks, head pose, cameras)
from ._eyes import *  # noqa: F401,F403  (issue 5: eye centres, gaze, mutual gaze)
from ._lbp import *  # noqa: F401,F403  (issue 7: LBP, SVM, kNN, recognisers)

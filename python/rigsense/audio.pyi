"""Type stubs of rigsense.audio (hand-written; see audio.py and docs/audio.md)."""
import enum
import os
from typing import Any, Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike

class MicArray:
    def __init__(self, positions_m: ArrayLike, sample_rate_hz: float = 16000.0, name: str = "user") -> None: ...
    @staticmethod
    def kinect_v1() -> MicArray: ...
    @property
    def name(self) -> str: ...
    @property
    def sample_rate_hz(self) -> float: ...
    @property
    def positions_m(self) -> npt.NDArray[np.float64]: ...
    @property
    def channels(self) -> int: ...
    @property
    def aperture_m(self) -> float: ...

class DoaStatus(enum.Enum):
    ok: int
    too_short: int
    too_quiet: int
    clipped: int

class DoaEstimate:
    success: bool
    status: DoaStatus
    azimuth_deg: float
    azimuth_rad: float
    confidence: float
    coherence: float
    rms_dbfs: float
    clipped_fraction: float
    frames_used: int
    time_s: float
    message: str
    def __bool__(self) -> bool: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: Union[int, slice]) -> Any: ...
    def __iter__(self) -> Iterator[float]: ...

class SoundSide(enum.Enum):
    left: int
    middle: int
    right: int

class KeywordHit:
    phrase: str
    id: str
    start_s: float
    end_s: float
    score: float

def read_wav(path: Union[str, os.PathLike], allow_truncated: bool = ...) -> Tuple[npt.NDArray[np.float32], float]: ...
def write_wav(path: Union[str, os.PathLike], samples: ArrayLike, sample_rate_hz: float, format: str = "int16") -> None: ...
class DoaOptions:
    frame_length: int
    hop_length: int
    min_frequency_hz: float
    max_frequency_hz: float
    speed_of_sound_m_per_s: float
    azimuth_min_deg: float
    azimuth_max_deg: float
    coarse_step_deg: float
    refined_peaks: int
    onset_ratio: float
    onset_memory: float
    min_onset_bins: int
    noise_floor_percentile: float
    noisy_onset_ratio: float
    noise_limited_snr_db: float
    coherence_memory: float
    source_distance_m: float
    min_rms_dbfs: float
    clip_level: float
    max_clipped_fraction: float
    def __init__(self, **kwargs: Any) -> None: ...
    def check(self) -> None: ...

def estimate_doa(samples: ArrayLike, fs: float, mic_positions: Union[ArrayLike, MicArray], **options: Any) -> DoaEstimate: ...
def estimate_doa_full(
    samples: ArrayLike,
    fs: float,
    mic_positions: Union[ArrayLike, MicArray],
    options: Optional[Union[DoaOptions, Dict[str, Any]]] = None,
    axis: Optional[int] = None,
    **fields: Any,
) -> DoaEstimate: ...
def gcc_phat(
    x_i: ArrayLike,
    x_j: ArrayLike,
    fs: float,
    interpolation: int = 4,
    parabolic_peak: bool = True,
    max_delay_s: float = 0.0,
    min_frequency_hz: float = 200.0,
    max_frequency_hz: float = 7000.0,
) -> Tuple[float, float]: ...
def sound_side(azimuth_deg: float, band_deg: float = 5.0, positive_azimuth_is_right: bool = True) -> str: ...
def simulate_room(
    dry: ArrayLike,
    array: MicArray,
    azimuth_deg: float,
    distance_m: float = 1.5,
    rt60_s: float = 0.3,
    snr_db: float = 20.0,
    max_order: int = 3,
    seed: int = 1,
) -> npt.NDArray[np.float32]: ...
def keyword_recognition_available() -> bool: ...

class MfccOptions:
    sample_rate_hz: float
    frame_s: float
    hop_s: float
    fft_size: int
    mel_bands: int
    coefficients: int
    low_hz: float
    high_hz: float
    pre_emphasis: float
    def check(self) -> None: ...
    def __init__(self, **kwargs: Any) -> None: ...

def mfcc(samples: npt.ArrayLike, options: MfccOptions = ...) -> npt.NDArray[np.float64]: ...
def mel_filter_bank(options: MfccOptions = ...) -> npt.NDArray[np.float64]: ...

class SpeakerRecognition:
    success: bool
    label: int
    probability: float
    mean_log_likelihood: float
    voiced_frames: int
    log_likelihoods: List[float]

class SpeakerRecognizer:
    def __init__(self, components: int = 16, voiced_range_db: float = 30.0, min_rms_dbfs: float = -50.0,
                 min_voiced_frames: int = 20, seed: int = 0, mfcc: MfccOptions = ...) -> None: ...
    def fit(self, utterances: Sequence[npt.ArrayLike], labels: Sequence[int], fs: float) -> None: ...
    def recognize(self, samples: npt.ArrayLike, fs: float) -> SpeakerRecognition: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def load(path: str) -> "SpeakerRecognizer": ...
    @property
    def classes_(self) -> List[int]: ...
    @property
    def fitted(self) -> bool: ...

class StreamingDoa:
    def __init__(
        self,
        array: MicArray,
        frames_per_estimate: int = 1,
        frame_length: int = 512,
        hop_length: int = 128,
        onset_ratio: float = 6.0,
        min_rms_dbfs: float = -60.0,
        history_s: float = 0.1,
        noise_floor_percentile: float = 20.0,
    ) -> None: ...
    def push(self, samples: ArrayLike, axis: Optional[int] = None) -> List[DoaEstimate]: ...
    def reset(self) -> None: ...

class DoaSmoother:
    def __init__(self, time_constant_s: float = 1.0) -> None: ...
    def update(self, estimate: DoaEstimate, time_s: float) -> DoaEstimate: ...
    def reset(self) -> None: ...

class SoundSideTracker:
    def __init__(self, band_deg: float = 5.0, hysteresis_deg: float = 1.0, positive_azimuth_is_right: bool = True) -> None: ...
    def update(self, azimuth_deg: float) -> str: ...
    def reset(self) -> None: ...

class KeywordRecognizer:
    def __init__(
        self, dictionary: Union[str, os.PathLike, Iterable[str], Mapping[str, str]], threshold: float = 1e-10, model_dir: str = ""
    ) -> None: ...
    @property
    def phrases(self) -> List[Tuple[str, str, float]]: ...
    @property
    def mode(self) -> str: ...
    def recognize(self, samples: ArrayLike, fs: float = 16000.0) -> List[KeywordHit]: ...
    def recognize_file(self, path: Union[str, os.PathLike]) -> List[KeywordHit]: ...

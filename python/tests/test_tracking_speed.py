"""Speed of the bound GM-PHD step against the numpy oracle, timed in this process on the same
measurements (interleaved, medians): the goal is at least 20x."""
import importlib.util
import sys
import time

import numpy as np

from conftest import reference_path

import rigsense.tracking as T


def test_step_is_20x_faster_than_the_numpy_oracle():
    path = reference_path("gmphd/gmphd_ref.py")
    spec = importlib.util.spec_from_file_location("gmphd_ref", path)
    ref = importlib.util.module_from_spec(spec)
    sys.modules["gmphd_ref"] = ref
    spec.loader.exec_module(ref)
    model = ref.model_vo_toolbox()
    truth, _ = ref.truth_vo_toolbox(model)
    rng = np.random.default_rng(11)
    t_ref, t_ours = [], []
    for _ in range(3):
        Z = ref.gen_meas(model, truth, rng)
        oracle = ref.GMPHD(model)
        ours = T.GmPhdFilter(T.GmPhdOptions.toolbox_scenario())
        for z in Z:
            t0 = time.perf_counter()
            oracle.step(z)
            t1 = time.perf_counter()
            ours.step(z)
            t2 = time.perf_counter()
            t_ref.append(t1 - t0)
            t_ours.append(t2 - t1)
    speedup = np.median(t_ref) / np.median(t_ours)
    print(f"numpy {1e3 * np.median(t_ref):.3f} ms/step, ours {1e3 * np.median(t_ours):.4f} ms/step, {speedup:.1f}x")
    assert speedup >= 20.0

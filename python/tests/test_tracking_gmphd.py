"""GM-PHD against the numpy oracle (../shared/reference/gmphd): value by value on its dump, and
OSPA against the oracle's own OSPA on random sets."""
import importlib.util
import sys

import numpy as np
import pytest

from conftest import reference_path

import rigsense.tracking as T

DUMP = "gmphd/dump_vo_toolbox_seed2024_3runs"


def load_oracle():
    path = reference_path("gmphd/gmphd_ref.py")
    spec = importlib.util.spec_from_file_location("gmphd_ref", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["gmphd_ref"] = module
    spec.loader.exec_module(module)
    return module


def by_run_and_scan(table):
    out = {}
    for row in table:
        out.setdefault((int(row[0]), int(row[1])), []).append(row[2:])
    return out


def test_estimates_match_the_oracle_dump_value_by_value():
    folder = reference_path(DUMP)
    meas = by_run_and_scan(np.loadtxt(folder / "meas.csv", delimiter=",", skiprows=1))
    est = by_run_and_scan(np.loadtxt(folder / "est.csv", delimiter=",", skiprows=1))
    worst, compared = 0.0, 0
    for run in range(3):
        f = T.GmPhdFilter(T.GmPhdOptions.toolbox_scenario())
        for k in range(1, 101):
            f.step(np.array(meas.get((run, k), np.zeros((0, 2)))))
            _, ours = f.estimates()
            # the dump's state order is [px, vx, py, vy]; ours [x, y, vx, vy]
            theirs = np.array(est.get((run, k), np.zeros((0, 4)))).reshape(-1, 4)[:, [0, 2, 1, 3]]
            assert len(ours) == len(theirs), f"run {run} scan {k}: {len(ours)} estimates, oracle {len(theirs)}"
            if len(ours):
                a = ours[np.lexsort((ours[:, 1], ours[:, 0]))]
                b = theirs[np.lexsort((theirs[:, 1], theirs[:, 0]))]
                worst = max(worst, float(np.abs(a - b).max()))
                compared += len(ours)
    assert compared > 500
    assert worst < 1e-6


def test_filter_matches_oracle_run_in_process_with_paper_merge():
    ref = load_oracle()
    model = ref.model_vo_toolbox()
    X, _ = ref.truth_vo_toolbox(model)
    Z = ref.gen_meas(model, X, np.random.default_rng(5))
    theirs_filter = ref.GMPHD(model, merge_style="paper")
    options = T.GmPhdOptions.toolbox_scenario()
    options.merge_style = "paper"
    ours_filter = T.GmPhdFilter(options)
    for k in range(40):
        theirs = theirs_filter.step(Z[k])[:, [0, 2, 1, 3]]
        ours_filter.step(Z[k])
        ours = ours_filter.estimates()[1]
        assert ours.shape == theirs.shape
        a = ours[np.lexsort((ours[:, 1], ours[:, 0]))]
        b = theirs[np.lexsort((theirs[:, 1], theirs[:, 0]))]
        np.testing.assert_allclose(a, b, atol=1e-6)


def test_ospa_and_gospa_match_the_oracle_metrics():
    ref = load_oracle()
    rng = np.random.default_rng(3)
    for trial in range(60):
        n, m = rng.integers(0, 7, size=2)
        X = rng.uniform(-150, 150, (n, 2))
        Y = rng.uniform(-150, 150, (m, 2))
        p = 1.0 if trial % 2 else 2.0
        assert T.ospa(X, Y, 100.0, p) == pytest.approx(ref.ospa(X, Y, 100.0, p)[0], abs=1e-9)
        assert T.ospa_components(X, Y, 100.0, p) == pytest.approx(ref.ospa(X, Y, 100.0, p), abs=1e-9)
        assert T.gospa(X, Y, 100.0, p)["distance"] == pytest.approx(ref.gospa(X, Y, 100.0, p, 2.0)[0], abs=1e-9)


def test_bad_input_gives_clear_results():
    f = T.GmPhdFilter(T.GmPhdOptions.toolbox_scenario())
    report = f.step(np.zeros((0, 2)))
    assert report.n_measurements == 0
    report = f.step(np.array([[np.nan, 1.0], [0.0, -10.0], [np.inf, 0.0]]))
    assert report.n_rejected == 2 and report.n_measurements == 3
    ids, states = f.estimates()
    assert np.all(np.isfinite(states))
    with pytest.raises(ValueError, match="measurements"):
        f.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="p_detection"):
        T.GmPhdOptions(p_detection=1.5)
    with pytest.raises(ValueError, match="unknown option"):
        T.GmPhdOptions(no_such_option=1)
    with pytest.raises(ValueError, match="merge_style"):
        T.GmPhdOptions(merge_style="fancy")
    with pytest.raises(ValueError, match="c"):
        T.ospa(np.zeros((1, 2)), np.zeros((1, 2)), c=-1.0)
    assert T.ospa(np.zeros((0, 2)), np.zeros((0, 2))) == 0.0
    assert T.ospa(np.zeros((0, 2)), np.zeros((2, 2)), c=50.0) == 50.0

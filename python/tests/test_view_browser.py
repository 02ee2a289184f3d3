"""The live view in a real browser (issue 28, part 3; docs/live-view.md).

The real runner replays the bundled session with its preview stream on; `python -m rigsense.view`
subscribes to it on loopback and serves the page; headless Chromium opens it. From the page's own
state (#view-state) and its pixels: every camera and Kinect pane shows a frame, the 3-D view holds
the rig's frusta and the child's skeleton, the primitives are listed; then the runner is stopped
(the page says so) and restarted (it recovers), and the view server is stopped and restarted
(the page says so, and its event stream reconnects).

Set RIGSENSE_VIEW_SCREENSHOT=path.png to keep the page's screenshot (docs/live-view.png).
"""
import json
import os
import shutil
import subprocess
import sys
import time

import pytest

from conftest import ROOT, free_port, runner_path, stop_processes
from headless_chromium import Chromium, chromium_binary

SESSION = ROOT / "examples" / "sessions" / "sim-2s-seed1"
SENSORS = sorted(s["id"] for s in json.loads((SESSION / "rig.json").read_text())["sensors"])

# JavaScript: per pane, the spread of its image's pixel values (0 for a blank or missing image).
PIXEL_SPREAD = """(() => {
  const out = {};
  for (const pane of document.querySelectorAll('.pane')) {
    const img = pane.querySelector('img');
    if (!img || !img.naturalWidth) { out[pane.dataset.sensor] = 0; continue; }
    const c = document.createElement('canvas');
    c.width = img.naturalWidth; c.height = img.naturalHeight;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let sum = 0, sq = 0, n = 0;
    for (let i = 0; i < d.length; i += 4 * 7) { const v = d[i + 1]; sum += v; sq += v * v; n++; }
    out[pane.dataset.sensor] = Math.sqrt(sq / n - (sum / n) ** 2);
  }
  return out;
})()"""

# JavaScript: the spread of the 3-D view's own pixels (a WebGL canvas that drew nothing is uniform).
ROOM_SPREAD = """(() => {
  const gl = document.querySelector('#room canvas');
  if (!gl) return 0;
  const c = document.createElement('canvas');
  c.width = gl.width; c.height = gl.height;
  const g = c.getContext('2d');
  g.drawImage(gl, 0, 0);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  let bright = 0;
  for (let i = 0; i < d.length; i += 4 * 5) if (d[i] + d[i + 1] + d[i + 2] > 150) bright++;
  return bright;
})()"""


def start_runner(folder, name, publish, control, speed):
    # slowed down, the 2 s session lasts long enough for the page to fill (the test stops it then)
    config = {"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "realtime": True, "speed": speed}],
              "robot_head": [0.0, 0.35, -0.25], "pupil_distance_m": 0.0521,
              "preview": {"fps": 4, "max_width": 320}}
    path = folder / f"{name}.json"
    path.write_text(json.dumps(config))
    return subprocess.Popen([str(runner_path()), str(path), "--output", str(folder / name), "--quiet",
                             "--publish", publish, "--control", control],
                            stdout=subprocess.DEVNULL, stderr=open(folder / f"{name}.err", "w"))


def start_view(publish, port, folder, env=None):
    process = subprocess.Popen([sys.executable, "-m", "rigsense.view", "--connect", publish, "--port", str(port),
                                "--lost-after", "1.5"], stdout=subprocess.PIPE,
                               stderr=open(folder / "view.err", "a"), text=True, env=env)
    line = process.stdout.readline()
    assert line.startswith("rigsense.view: http://127.0.0.1:"), (line, (folder / "view.err").read_text())
    return process


def test_the_page_shows_every_sensor_the_room_and_survives_losing_the_runner(tmp_path):
    binary = chromium_binary()
    if binary is None:
        pytest.skip("chromium not installed (Debian: apt-get install chromium; scripts/packages.txt lists it)")
    pytest.importorskip("zmq")
    from rigsense import view
    if view.find_three() is None:
        pytest.skip("three.js not installed: run scripts/fetch-web-assets (npm) for the 3-D view")
    runner_path()  # skips when the runner is not built

    publish, control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    http_port = free_port()
    processes = []
    browser = None
    try:
        processes.append(start_view(publish, http_port, tmp_path))
        processes.append(start_runner(tmp_path, "first", publish, control, 0.1))
        browser = Chromium(binary, log=tmp_path / "chromium.log")
        browser.navigate(f"http://127.0.0.1:{http_port}/")

        def full(state):
            panes = state["panes"]
            scene = state["scene"]
            return (state["runner"] == "connected" and state["three"] is True
                    and sorted(panes) == SENSORS and all(p["loaded"] >= 2 and p["width"] > 0 for p in panes.values())
                    and scene["sensors"] == len(SENSORS) and scene["frusta"] == len(SENSORS)
                    and any(p["is_child"] and p["joints"] == 10 for p in scene["people"]) and scene["bones"] >= 9
                    and scene["robot_head"] and scene["table"] and scene["objects"] and scene["rendered"] > 5
                    and state["primitives"]["total"] >= 27 and state["primitives"]["valid"] >= 5)

        state = browser.wait_for(full, 40, "a frame in every pane, the frusta and the skeleton")
        assert state["scene"]["webgl"], state["scene"]
        spread = browser.evaluate(PIXEL_SPREAD)
        assert sorted(spread) == SENSORS
        assert all(v > 5 for v in spread.values()), f"a pane's frame is blank: {spread}"
        assert browser.evaluate(ROOM_SPREAD) > 500, "the 3-D view drew nothing bright (frusta, skeleton, labels)"
        # the skeleton is drawn into the Kinect that sees it (projected with the rig's calibration)
        assert state["panes"]["kinect0"]["overlays"] >= 9, state["panes"]
        rows = browser.evaluate("document.querySelectorAll('#primitives tr').length")
        assert rows >= 27
        time.sleep(0.5)  # the latest thumbnails decoded and drawn
        shot = tmp_path / "live-view.png"
        browser.screenshot(shot)
        assert shot.stat().st_size > 20000
        if os.environ.get("RIGSENSE_VIEW_SCREENSHOT"):
            shutil.copyfile(shot, os.environ["RIGSENSE_VIEW_SCREENSHOT"])

        # the runner goes away: the page says so ...
        frames_before = {k: v["frames"] for k, v in state["panes"].items()}
        stop_processes([processes[1]])
        state = browser.wait_for(lambda s: s["runner"] == "lost", 10, "the runner lost")
        status = browser.evaluate("document.getElementById('status').textContent")
        assert status.startswith("runner lost"), status
        assert browser.evaluate("document.body.dataset.runner") == "lost"
        # ... and recovers when it is back on the same endpoint
        processes[1] = start_runner(tmp_path, "second", publish, control, 0.3)
        browser.wait_for(lambda s: s["runner"] == "connected"
                         and all(s["panes"][k]["frames"] > frames_before[k] + 2 for k in SENSORS),
                         30, "the runner back and new frames in every pane")
        assert browser.evaluate("document.getElementById('status').textContent").startswith("runner connected")

        # the view server goes away: the page says so, and its event stream comes back by itself
        events_before = browser.page_state()["events"]
        stop_processes([processes[0]])
        browser.wait_for(lambda s: s["server"] == "lost", 10, "the view server lost")
        assert browser.evaluate("document.getElementById('status').textContent").startswith("view server lost")
        processes[0] = start_view(publish, http_port, tmp_path)
        browser.wait_for(lambda s: s["server"] == "connected" and s["events"] > events_before + 2
                         and s["runner"] == "connected", 20, "the view server back")
        assert not browser.page_state()["errors"]
    finally:
        if browser is not None:
            browser.close()
        stop_processes(processes)


def test_the_page_says_when_the_runner_sends_no_preview_and_three_js_is_missing(tmp_path):
    binary = chromium_binary()
    if binary is None:
        pytest.skip("chromium not installed (Debian: apt-get install chromium; scripts/packages.txt lists it)")
    pytest.importorskip("zmq")
    runner = runner_path()
    publish, control, http_port = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}", free_port()
    config = tmp_path / "plain.json"
    config.write_text(json.dumps({"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "speed": 0.2}]}))
    # a view without three.js (as a pip install without RIGSENSE_THREE_DIR)
    no_three = dict(os.environ, RIGSENSE_THREE_DIR=str(tmp_path / "no-three"))
    processes = [start_view(publish, http_port, tmp_path, env=no_three)]
    browser = None
    try:
        processes.append(subprocess.Popen([str(runner), str(config), "--output", str(tmp_path / "out"), "--quiet",
                                           "--publish", publish, "--control", control], stderr=subprocess.DEVNULL))
        browser = Chromium(binary, log=tmp_path / "chromium.log")
        browser.navigate(f"http://127.0.0.1:{http_port}/")
        state = browser.wait_for(lambda s: s["runner"] == "connected" and s["events"] > 9, 20, "the runner connected")
        assert state["panes"] == {} and state["primitives"]["total"] >= 27
        status = browser.evaluate("document.getElementById('status').textContent")
        assert "no preview stream: add \"preview\" to the runner's config" in status, status
        assert state["three"] is False
        note = browser.evaluate("document.getElementById('room-note').textContent")
        assert note.startswith("3-D view unavailable: three.js is not installed"), note
    finally:
        if browser is not None:
            browser.close()
        stop_processes(processes)

"""Shared pytest helpers: where the real data, the reference oracles and the built runner live."""
import os
import random
import socket
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("RIGSENSE_DATA", ROOT.parent / "shared" / "data"))
REFERENCE = Path(os.environ.get("RIGSENSE_REFERENCE", ROOT.parent / "shared" / "reference"))


def data_path(relative: str) -> Path:
    """`relative` under the data folder; skips the test with a clear message when absent."""
    path = DATA / relative
    if not path.exists():
        pytest.skip(f"real data absent: {relative} not found under RIGSENSE_DATA={DATA}")
    return path


def reference_path(relative: str) -> Path:
    path = REFERENCE / relative
    if not path.exists():
        pytest.skip(f"reference oracle absent: {relative} not found under RIGSENSE_REFERENCE={REFERENCE}")
    return path


def app_path(name: str) -> Path:
    """A built command (RIGSENSE_BUILD_DIR, default build/): src/apps' rigsense-runner,
    rigsense-calibrate, ...; skips when it is not built."""
    build = Path(os.environ.get("RIGSENSE_BUILD_DIR", ROOT / "build"))
    app = build / "src" / "apps" / name
    if not app.exists():
        pytest.skip(f"{name} not built at {app}")
    return app


def runner_path() -> Path:
    """The built rigsense-runner; skips when it is not built."""
    return app_path("rigsense-runner")


def _ephemeral_ports_start() -> int:
    try:
        return int(Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768  # Linux's default


_EPHEMERAL_PORTS_START = _ephemeral_ports_start()
_handed_out = set()


def free_port() -> int:
    """A loopback TCP port free right now, below the kernel's ephemeral range, and not one this
    process handed out before. Below that range, no process's outgoing connection takes it as its
    own source port, and a ZeroMQ socket that connects to it before anyone binds it cannot connect
    to itself. Bound to 0, the kernel gave ports from that range: a runner then failed to bind
    its publish port ("Address already in use") while the view connecting to it retried (the
    browser test, once under load)."""
    upper = _EPHEMERAL_PORTS_START
    for _ in range(1000):
        port = random.randrange(20000, upper)
        if port in _handed_out:
            continue
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
        _handed_out.add(port)
        return port
    raise RuntimeError(f"no free loopback port in 20000-{upper - 1}")


def stop_processes(processes, timeout_s: float = 10):
    """SIGTERM to each process still running, then waits; kills one that does not end in time."""
    import signal
    for p in processes:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    for p in processes:
        try:
            p.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            p.kill()


def speak(text: str, folder: Path, voice: str = ""):
    """`text` said by espeak-ng (`voice`, e.g. "en+f2"; default its own), at 16 kHz mono float32."""
    import shutil

    from rigsense import audio
    if not (shutil.which("espeak-ng") and shutil.which("sox")):
        pytest.skip("espeak-ng or sox not installed")
    raw, wav = folder / "raw.wav", folder / "speech.wav"
    subprocess.run(["espeak-ng", *(["-v", voice] if voice else []), "-w", str(raw), text], check=True,
                   capture_output=True)
    subprocess.run(["sox", "-R", str(raw), "-r", "16000", "-c", "1", "-b", "16", str(wav)], check=True,
                   capture_output=True)
    samples, rate = audio.read_wav(wav)
    assert rate == 16000
    return samples[:, 0].copy()


def run_runner(config: dict, folder: Path, name: str = "run", timeout_s: float = 180) -> list:
    """Runs rigsense-runner on `config` (written to folder/<name>.json, so relative paths in it are
    from `folder`) on free loopback ports; asserts it exits 0 and returns its JSONL log's messages."""
    import json

    from rigsense import rig
    path = folder / f"{name}.json"
    path.write_text(json.dumps(config))
    out = folder / name
    done = subprocess.run([str(runner_path()), str(path), "--output", str(out), "--quiet",
                           "--publish", f"tcp://127.0.0.1:{free_port()}", "--control", f"tcp://127.0.0.1:{free_port()}"],
                          timeout=timeout_s, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return list(rig.read_log(out / "primitives.jsonl"))

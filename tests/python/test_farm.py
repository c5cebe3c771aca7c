"""focus.farm: a shot's frames over Dask workers give the bytes of the serial run, name the frames that fail, and
survive a worker killed in the middle. Frames are 64×48 so that a run takes seconds; every process a test starts
is stopped by it."""
import json
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import focus

pytest.importorskip("distributed", reason="Dask's distributed (python3-distributed) is not installed")

# The event loop Dask's client starts in a test's thread.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")

FRAMES = 12
LENS = "--lens:focal=35:fstop=1.4:focus=1.1"
TIMEOUT_S = 180


def shot_arguments(folder, frames=FRAMES):
    # --nosoftwareattrib: no ImageHistory naming each run's own output folder, so the bytes can match.
    return [str(folder / "in.#.exr"), LENS, "--defocus", "-o", str(folder / "out.#.exr"),
            "--frames", f"1-{frames}", "--nosoftwareattrib"]


@pytest.fixture(scope="module")
def shot(tmp_path_factory, run_focustool):
    """A folder with in.0001.exr … in.0012.exr (the sample scene at 64×48, each frame brighter) and the serial
    run's outputs in serial/."""
    folder = tmp_path_factory.mktemp("shot")
    run_focustool("--samplescene:width=64:height=48", "-o:type=float", folder / "base.exr")
    base = focus.read(str(folder / "base.exr"))
    names = list(base.spec().channelnames)
    pixels = base.get_pixels()
    for frame in range(1, FRAMES + 1):
        frame_pixels = pixels.copy()
        frame_pixels[..., :3] *= 1 + frame / FRAMES
        focus.write(frame_pixels, str(folder / f"in.{frame:04d}.exr"), channels=names, type="float")
    serial = folder / "serial"
    serial.mkdir()
    arguments = shot_arguments(folder)
    arguments[4] = str(serial / "out.#.exr")
    assert focus.run(arguments) == 0
    return folder


def output_folder(shot, name):
    folder = shot / name
    folder.mkdir()
    return folder


def farm_arguments(shot, folder, frames=FRAMES):
    arguments = shot_arguments(shot, frames)
    arguments[4] = str(folder / "out.#.exr")
    return arguments


def assert_frames_as_serial(shot, folder, frames=range(1, FRAMES + 1)):
    for frame in frames:
        name = f"out.{frame:04d}.exr"
        assert (folder / name).read_bytes() == (shot / "serial" / name).read_bytes(), name


def farm(*options_and_arguments):
    return subprocess.run([sys.executable, "-m", "focus.farm", *options_and_arguments], capture_output=True,
                          text=True, timeout=TIMEOUT_S)


def test_local_cluster_writes_the_serial_runs_bytes(shot):
    folder = output_folder(shot, "local")
    done = farm("--chunk", "3", "--threads", "1", "--", *farm_arguments(shot, folder))
    assert done.returncode == 0, done.stderr
    for frame in range(1, FRAMES + 1):
        assert f"frame {frame} done" in done.stderr
    assert_frames_as_serial(shot, folder)


def test_failed_frames_are_named_and_the_others_written(shot):
    folder = output_folder(shot, "failing")
    damaged = shot / "damaged"
    damaged.mkdir()
    for frame in range(1, 5):
        source = shot / f"in.{frame:04d}.exr"
        (damaged / source.name).write_bytes(source.read_bytes()[:200] if frame == 3 else source.read_bytes())
    arguments = farm_arguments(shot, folder, frames=4)
    arguments[0] = str(damaged / "in.#.exr")
    done = farm("--retries", "0", "--", *arguments)
    assert done.returncode == 1
    assert "3 frames done, 1 failed: 3" in done.stderr
    assert re.search(r"frame 3: .*in\.0003\.exr", done.stderr), done.stderr
    assert not (folder / "out.0003.exr").exists()
    assert_frames_as_serial(shot, folder, frames=[1, 2, 4])


def test_bad_arguments_exit_2(shot):
    assert farm("--chunk", "0", "--", *shot_arguments(shot)).returncode == 2
    no_frames = farm("--", str(shot / "base.exr"), "--info")
    assert no_frames.returncode == 2 and "name no frames" in no_frames.stderr


def stop(process):
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def wait_for(condition, what, timeout_s=60):
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


@pytest.fixture
def scheduler_and_two_workers(tmp_path):
    """A dask-scheduler and two dask-worker processes (one thread, no nanny) on 127.0.0.1, on free ports: the
    scheduler's address and the workers' processes."""
    scheduler_file = tmp_path / "scheduler.json"
    loopback = ["--host", "127.0.0.1", "--no-dashboard"]
    started = []
    try:
        started.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", *loopback, "--port", "0",
             "--scheduler-file", str(scheduler_file), "--idle-timeout", "600"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        wait_for(lambda: scheduler_file.exists() and scheduler_file.stat().st_size > 0, "the scheduler")
        address = json.loads(scheduler_file.read_text())["address"]
        for name in ("a", "b"):
            started.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", *loopback, "--nthreads", "1", "--no-nanny",
                 "--name", name, "--death-timeout", "60", "--local-directory", str(tmp_path / name),
                 "--scheduler-file", str(scheduler_file)],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        yield address, started[1:]
    finally:
        for process in reversed(started):
            stop(process)


def test_a_worker_killed_in_the_middle(shot, scheduler_and_two_workers):
    address, (doomed, survivor) = scheduler_and_two_workers
    folder = output_folder(shot, "cluster")
    run = subprocess.Popen([sys.executable, "-m", "focus.farm", "--scheduler", address, "--threads", "1", "--",
                            *farm_arguments(shot, folder)], stderr=subprocess.PIPE, text=True)
    try:
        lines = []
        for line in run.stderr:
            lines.append(line)
            if " done in " in line:
                break
        doomed.send_signal(signal.SIGKILL)
        doomed.wait(timeout=20)
        lines += run.stderr.readlines()
        assert run.wait(timeout=TIMEOUT_S) == 0, "".join(lines)
    finally:
        stop(run)
    assert survivor.poll() is None
    assert_frames_as_serial(shot, folder)
    # Each frame once, whole; at most the hidden temporary of a write the kill cut short is left beside them.
    names = {path.name for path in folder.iterdir()}
    assert {name for name in names if not name.startswith(".")} == {f"out.{f:04d}.exr" for f in range(1, FRAMES + 1)}
    assert all(re.fullmatch(r"\.fo-\w{6}\.exr", name) for name in names if name[0] == ".")

"""focus.farm: a focustool command line over a shot's frames, spread over a Dask cluster.

    python3 -m focus.farm [--scheduler tcp://HOST:8786] [--chunk N] [--retries N] [--threads N] [--workers N]
                          -- FOCUSTOOL ARGUMENTS WITH A FRAME PATTERN

The frames the arguments name (``--frames 1001-1100``, ``shot.#.exr``, ``shot.1001-1100#.exr``: what
``focus.frames_of`` finds) are split into chunks of consecutive frames, one Dask task each. A task runs its frames
one at a time through ``focus.run``, the focustool command line in the worker's own process (no shell, no new
process), with ``--frames FRAME`` in front of the arguments; each frame's status and seconds are reported as it
ends. Dask runs a chunk again on another worker when its worker is lost, and up to ``--retries`` more times when a
frame of it fails. Outputs are written atomically and a frame gives the same bytes on any worker, so a chunk run
again rewrites its frames whole.

Without ``--scheduler`` the frames run on a LocalCluster of ``--workers`` processes of one thread each on this
machine. Exit status: 0 every frame done, 1 some frame failed (each named on stderr), 2 the arguments are wrong.
"""
import argparse
import contextlib
import io
import sys
import time
import uuid

import focus

PROGRESS_TOPIC = "focus-farm"


class FramesFailed(Exception):
    """The frames of a chunk that failed: [(frame, message)]."""


def _first_error(text):
    """The first error line of a run (the frame's own; the frames summary follows it)."""
    lines = [line for line in text.splitlines() if line.strip() and "warning:" not in line]
    return lines[0] if lines else ""


def run_chunk(arguments, frames, topic):
    """Runs the focustool `arguments` for each of `frames` in this process, one frame at a time; logs
    (frame, status, seconds, message, worker) on the Dask event `topic` as each ends. Returns those of every frame, or
    raises FramesFailed, which Dask's retries answer, when some failed."""
    from distributed import get_worker

    worker = get_worker()
    results, failed = [], []
    for frame in frames:
        errors = io.StringIO()
        start = time.perf_counter()
        status = focus.run(["--frames", str(frame), *arguments], out=io.StringIO(), err=errors)
        result = (frame, status, time.perf_counter() - start, _first_error(errors.getvalue()))
        worker.log_event(topic, (*result, worker.name))
        results.append(result)
        if status != 0:
            failed.append((frame, result[3]))
    if failed:
        raise FramesFailed(failed)
    return results


def _arguments_without_frames(arguments):
    """`arguments` without a --frames LIST, which each chunk sets for itself."""
    kept, skip = [], False
    for argument in arguments:
        if skip:
            skip = False
        elif argument == "--frames":
            skip = True
        else:
            kept.append(argument)
    return kept


def _parse(argv):
    parser = argparse.ArgumentParser(
        prog="focustool-farm",
        usage="%(prog)s [--scheduler ADDRESS] [--chunk N] [--retries N] [--threads N] [--workers N] -- "
        "FOCUSTOOL ARGUMENTS",
        description="Run a focustool command line over its frames on a Dask cluster (docs/python.md).")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="the Dask scheduler, tcp://HOST:8786 (default: a LocalCluster on this machine)")
    parser.add_argument("--chunk", type=int, default=1, metavar="N", help="frames per task (default 1)")
    parser.add_argument("--retries", type=int, default=1, metavar="N",
                        help="more runs of a chunk with a failed frame (default 1)")
    parser.add_argument("--threads", type=int, metavar="N",
                        help="focustool's --threads for every frame (default: focustool's, all cores)")
    parser.add_argument("--workers", type=int, default=2, metavar="N",
                        help="LocalCluster worker processes, one thread each (default 2)")
    split = argv.index("--") if "--" in argv else len(argv)
    options = parser.parse_args(argv[:split])
    command = argv[split + 1:]
    if not command:
        parser.error("no focustool arguments: they follow a '--'")
    if options.chunk < 1 or options.retries < 0 or options.workers < 1:
        parser.error("--chunk and --workers must be at least 1, --retries at least 0")
    if options.threads is not None:
        if "--threads" in command:
            parser.error("--threads is given twice: to the farm and to focustool")
        command = ["--threads", str(options.threads), *command]
    return parser, options, command


def _print_progress(event):
    frame, status, seconds, message, worker = event[1]
    outcome = f"done in {seconds:.2f} s" if status == 0 else f"failed: {message}"
    print(f"focustool-farm: frame {frame} {outcome} (worker {worker})", file=sys.stderr, flush=True)


@contextlib.contextmanager
def _client(options):
    """A client of --scheduler, or of a LocalCluster it starts and stops."""
    from distributed import Client, LocalCluster

    if options.scheduler:
        with Client(options.scheduler) as client:
            yield client
        return
    with LocalCluster(n_workers=options.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        yield client


def _run_chunks(client, command, chunks, retries):
    """Submits every chunk and waits for them all; {frame: message} for the frames that failed."""
    from distributed import as_completed

    topic = f"{PROGRESS_TOPIC}-{uuid.uuid4().hex}"
    client.subscribe_topic(topic, _print_progress)
    futures = {client.submit(run_chunk, command, chunk, topic, retries=retries, pure=False,
                             key=f"focus-farm-{chunk[0]}-{chunk[-1]}-{uuid.uuid4().hex}"): chunk
               for chunk in chunks}
    failed = {}
    for future in as_completed(futures):
        try:
            future.result()
        except FramesFailed as error:
            failed.update(dict(error.args[0]))
        except Exception as error:  # the task could not run: its workers lost, the module missing, …
            failed.update({frame: f"{type(error).__name__}: {error}" for frame in futures[future]})
    client.unsubscribe_topic(topic)
    return failed


def main(argv=None):
    parser, options, command = _parse(sys.argv[1:] if argv is None else list(argv))
    if not hasattr(focus, "run") or not hasattr(focus, "frames_of"):
        parser.exit(2, "focustool-farm: this focus module has no focus.run and focus.frames_of "
                       "(it was built without focustool's command line library)\n")
    try:
        frames = focus.frames_of(command)
    except ValueError as error:
        parser.exit(2, f"focustool-farm: {error}\n")
    if not frames:
        parser.exit(2, "focustool-farm: the arguments name no frames (--frames LIST, or a #, @ or %0Nd pattern)\n")
    per_frame = _arguments_without_frames(command)
    chunks = [frames[i:i + options.chunk] for i in range(0, len(frames), options.chunk)]
    try:
        with _client(options) as client:
            failed = _run_chunks(client, per_frame, chunks, options.retries)
    except OSError as error:  # the scheduler cannot be reached
        print(f"focustool-farm: {options.scheduler}: {error}", file=sys.stderr)
        return 1
    done = len(frames) - len(failed)
    if not failed:
        print(f"focustool-farm: {done} frames done", file=sys.stderr)
        return 0
    print(f"focustool-farm: {done} frames done, {len(failed)} failed: "
          + ", ".join(str(frame) for frame in sorted(failed)), file=sys.stderr)
    for frame in sorted(failed):
        print(f"focustool-farm: frame {frame}: {failed[frame]}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())

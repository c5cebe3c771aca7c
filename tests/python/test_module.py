"""The Python module against the command line: the same file for the same command, NumPy in and out, deep
images through ImageBuf, and errors as exceptions carrying focustool's one-line message."""
import json
import threading
import time

import numpy as np
import OpenImageIO as oiio
import pytest

import focus
from conftest import SAMPLES

SCENE = SAMPLES / "scene.exr"
SCENE_LENS = dict(focal=35, fstop=1.4, focus=1.1)
DEEP_LENS = dict(focal=50, fstop=2, focus=0.8, units="m")


def modifiers(options):
    return "".join(f":{key}={value}" for key, value in options.items())


def pixels(buf):
    return buf.get_pixels(oiio.FLOAT)


# The command line records its own line in ImageHistory, and the module's calls have none.
MAKER_ATTRIBUTES = {"Software", "ImageHistory"}


def assert_same_file(a, b):
    """The same pixels in the same stored types, and the same header but for who made it and when."""
    ours, theirs = oiio.ImageBuf(str(a)), oiio.ImageBuf(str(b))
    assert ours.nativespec().channelformats == theirs.nativespec().channelformats
    assert ours.nativespec().format == theirs.nativespec().format
    assert np.array_equal(pixels(ours), pixels(theirs))

    def header(buf):
        return {p.name: p.value for p in buf.spec().extra_attribs if p.name not in MAKER_ATTRIBUTES}

    assert header(ours) == header(theirs)


def test_defocus_writes_the_same_bytes_as_the_command_line(tmp_path, run_focustool):
    run_focustool(SCENE, "--lens" + modifiers(SCENE_LENS), "--defocus:psf=blades:blades=6", "-o", tmp_path / "cli.exr")
    image = focus.read(str(SCENE))
    focus.write(focus.defocus(image, focus.Lens(**SCENE_LENS), psf="blades", blades=6), str(tmp_path / "py.exr"))
    assert_same_file(tmp_path / "py.exr", tmp_path / "cli.exr")
    assert oiio.ImageBuf(str(tmp_path / "cli.exr")).spec().get_string_attribute("Software").startswith("focustool ")


def test_lensinfo_is_the_command_lines_json(run_focustool):
    lens = dict(focal=55, fstop=5.6, focus=2000, units="mm", model="potmesil")
    printed = json.loads(run_focustool("--lensinfo" + modifiers(lens)).stdout)
    assert focus.lensinfo(focus.Lens(**lens)) == printed


def test_lens_keywords_and_replace():
    lens = focus.Lens(focal=55, fstop=2.8, focus=0.55, units="m", sensor=30)
    assert (lens.focal, lens.fstop, lens.focus, lens.units, lens.sensor) == (55, 2.8, 0.55, "m", 30)
    pulled = lens.replace(focus=1.2)
    assert (pulled.focus, pulled.focal, lens.focus) == (1.2, 55, 0.55)
    assert focus.lensinfo(pulled)["focus_distance_mm"] == 1200
    assert "focal=55.0" in repr(lens)


def test_numpy_round_trip(tmp_path):
    rng = np.random.default_rng(7)
    array = rng.random((12, 16, 5), dtype=np.float32)
    channels = ["R", "G", "B", "A", "Z"]
    focus.write(array, str(tmp_path / "array.exr"), channels=channels, type="float")
    back = focus.read(str(tmp_path / "array.exr"))
    assert list(back.spec().channelnames) == channels
    assert np.array_equal(pixels(back), array)


def test_numpy_input_defocuses_as_its_imagebuf():
    image = focus.read(str(SCENE))
    names = list(image.spec().channelnames)
    lens = focus.Lens(**SCENE_LENS)
    expected = pixels(focus.defocus(image, lens))
    array = pixels(image)
    assert np.array_equal(pixels(focus.defocus(array, lens, channels=names)), expected)
    # Layouts the ImageBuf cannot wrap (channels apart, other types) are converted first.
    planar = np.ascontiguousarray(array.transpose(2, 0, 1)).transpose(1, 2, 0)
    assert np.array_equal(pixels(focus.defocus(planar, lens, channels=names)), expected)
    assert np.array_equal(pixels(focus.defocus(array.astype(np.float64), lens, channels=names)), expected)


def test_deep_image_through_imagebuf(tmp_path, deep_exr, run_focustool):
    image = focus.read(str(deep_exr))
    assert image.deep
    lens = focus.Lens(**DEEP_LENS)
    flat = focus.defocus(image, lens)
    assert not flat.deep and flat.spec().width == 48 and flat.spec().height == 32
    # The command line keeps the input file's channel types, which an ImageBuf in memory no longer knows: float.
    focus.write(flat, str(tmp_path / "py.exr"), type="float")
    run_focustool(deep_exr, "--lens" + modifiers(DEEP_LENS), "--defocus", "-o:type=float", tmp_path / "cli.exr")
    assert_same_file(tmp_path / "py.exr", tmp_path / "cli.exr")


def test_refocus_and_freqmap_as_the_command_line(tmp_path, deep_exr, run_focustool):
    lens = focus.Lens(**DEEP_LENS)
    image = focus.read(str(deep_exr))
    focus.write(focus.refocus(image, lens, spp=4), str(tmp_path / "refocus_py.exr"), type="float")
    run_focustool(deep_exr, "--lens" + modifiers(DEEP_LENS), "--refocus:spp=4", "-o:type=float",
                  tmp_path / "refocus_cli.exr")
    assert_same_file(tmp_path / "refocus_py.exr", tmp_path / "refocus_cli.exr")
    maps = focus.freqmap(image, lens, grid=8)
    assert list(maps.spec().channelnames) == ["bandwidth", "density", "lensvariance", "lenssamples"]
    focus.write(maps, str(tmp_path / "maps_py.exr"), type="float")
    run_focustool(deep_exr, "--lens" + modifiers(DEEP_LENS), "--freqmap:grid=8", "-o:type=float",
                  tmp_path / "maps_cli.exr")
    assert_same_file(tmp_path / "maps_py.exr", tmp_path / "maps_cli.exr")


def test_header_lens_when_none_is_given(tmp_path, deep_exr, run_focustool):
    described = focus.read(str(deep_exr))
    described.specmod().attribute("aperture", 2.0)
    described.specmod().attribute("focus", 0.8)  # OpenEXR's focus, metres
    focus.write(described, str(tmp_path / "described.exr"), type="float")
    image = focus.read(str(tmp_path / "described.exr"))
    focus.write(focus.defocus(image), str(tmp_path / "py.exr"), type="float")
    run_focustool(tmp_path / "described.exr", "--defocus", "-o:type=float", tmp_path / "cli.exr")
    assert_same_file(tmp_path / "py.exr", tmp_path / "cli.exr")
    with pytest.raises(RuntimeError, match="needs a lens"):
        focus.defocus(focus.read(str(deep_exr)))


def test_errors_carry_the_command_lines_message(tmp_path, run_focustool):
    missing = tmp_path / "missing.exr"
    printed = run_focustool(missing, "-o", tmp_path / "out.exr", check=False).stderr.strip()
    with pytest.raises(RuntimeError) as raised:
        focus.read(str(missing))
    assert printed == "focustool: " + str(raised.value)
    image = focus.read(str(SCENE))
    with pytest.raises(RuntimeError, match="psf=bokeh is not lommel"):
        focus.defocus(image, focus.Lens(**SCENE_LENS), psf="bokeh")
    with pytest.raises(ValueError, match="unknown keyword blade "):
        focus.defocus(image, focus.Lens(**SCENE_LENS), blade=6)
    with pytest.raises(ValueError, match="f-number must be positive"):
        focus.Lens(fstop=0)
    with pytest.raises(ValueError, match="channels"):
        focus.defocus(np.zeros((4, 4, 5), np.float32), focus.Lens(), channels=["R", "G", "B"])
    with pytest.raises(TypeError, match="ImageBuf or a NumPy array"):
        focus.defocus("scene.exr", focus.Lens())


def test_warnings_become_python_warnings():
    array = np.ones((8, 8, 5), np.float32)
    array[..., 4] = 2.0  # Z, metres
    array[3, 3, 0] = np.nan
    with pytest.warns(RuntimeWarning, match="dropped 1 samples with NaN"):
        focus.defocus(array, focus.Lens(**SCENE_LENS), channels=["R", "G", "B", "A", "Z"])


def count_turns(keep_going):
    """How often this thread goes round an empty loop while keep_going() holds."""
    turns = 0
    while keep_going():
        turns += 1
    return turns


def test_the_gil_is_released_while_a_command_works():
    image = focus.read(str(SCENE))
    lens = focus.Lens(**SCENE_LENS)
    solo_seconds = 0.2
    solo_turns = count_turns(lambda until=time.perf_counter() + solo_seconds: time.perf_counter() < until)
    started = threading.Event()
    work_seconds = []

    def work():
        started.set()
        start = time.perf_counter()
        focus.defocus(image, lens, psf="blades", threads=1)
        work_seconds.append(time.perf_counter() - start)

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    turns = count_turns(worker.is_alive)
    worker.join()
    # Held through the command, the GIL would let this thread run only before and after it: under 1% of its own
    # pace over the call; released, it keeps a good part of it.
    assert turns / work_seconds[0] > 0.05 * solo_turns / solo_seconds

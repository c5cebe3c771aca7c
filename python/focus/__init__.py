"""focus: a real camera's depth of field for rendered images, from Python.

focustool's commands as functions. Images are OpenImageIO ImageBufs, or NumPy arrays H×W×C with their channels
named (``channels=["R", "G", "B", "A", "Z"]``); results are ImageBufs. Options are the commands' modifiers as
keywords (``psf="blades", blades=6``), plus ``threads=``, ``colorconfig=`` and ``maxmem=``. Errors raise
RuntimeError (ValueError for an unknown keyword or a bad lens value) with focustool's one-line message; the GIL
is released while a command works. docs/python.md has the whole story; focus.farm spreads a shot's frames over
Dask workers.
"""
from ._focus import Lens, __version__, defocus, freqmap, lensinfo, read, refocus, write

__all__ = ["Lens", "lensinfo", "read", "write", "defocus", "refocus", "freqmap", "__version__"]

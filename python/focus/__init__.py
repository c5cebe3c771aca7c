"""focus: a real camera's depth of field for rendered images, from Python.

focustool's commands as functions: Lens, lensinfo, read, write, defocus, refocus, freqmap; and, where the module
is built with focustool's command line library, run (a whole command line in this process) and frames_of.
Images are OpenImageIO ImageBufs, or NumPy arrays H×W×C with their channels named
(``channels=["R", "G", "B", "A", "Z"]``); results are ImageBufs. Options are the commands' modifiers as keywords
(``psf="blades", blades=6``), plus ``threads=``, ``colorconfig=`` and ``maxmem=``. Errors raise RuntimeError
(ValueError for an unknown keyword or a bad lens value) with focustool's one-line message; the GIL is released
while a command works. focus.farm spreads a shot's frames over Dask workers. docs/python.md has the details.
"""
from ._focus import *  # noqa: F401,F403  (the functions above)
from ._focus import __version__  # noqa: F401

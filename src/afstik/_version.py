"""The installed package's version, from its metadata (pyproject.toml's version).

A module of its own so that any module can read the version without
importing the package root (and with it the whole public API).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("afstik")
except PackageNotFoundError:  # a source tree on sys.path, not installed
    __version__ = "0+unknown"

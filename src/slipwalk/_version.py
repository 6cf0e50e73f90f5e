"""The installed package's version (``0+unknown`` when run from a bare source tree)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("slipwalk")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0+unknown"

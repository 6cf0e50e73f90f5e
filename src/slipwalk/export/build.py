"""Build an export and programs against it with the system's C compiler (tests, bench).

Builds go through the export's own Makefile, so what is tested is what a user builds.
DAQP's objects, the same for every export, can be kept in a cache folder between builds.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path

from ..errors import ExportError
from .generate import CFLAGS, DAQP_CFLAGS, daqp_file, daqp_sources

LIBRARY = "libslipwalk_mpc.a"
SHARED = "libslipwalk_mpc.so"


def compiler() -> str | None:
    """The path of ``cc`` (and ``make``), or None when either is missing."""
    cc, make = shutil.which("cc"), shutil.which("make")
    return cc if cc and make else None


def _run(args: list[str], what: str, cwd: Path | None = None, stdin: str | None = None) -> str:
    try:
        done = subprocess.run(
            args, cwd=cwd, input=stdin, capture_output=True, text=True, timeout=600, check=False
        )
    except OSError as exc:
        raise ExportError(f"{what}: cannot run {args[0]} ({exc.strerror})") from exc
    if done.returncode != 0:
        tail = " | ".join((done.stderr or done.stdout).strip().splitlines()[-6:])
        raise ExportError(f"{what} failed (exit {done.returncode}): {tail}")
    return done.stdout


def _daqp_key() -> str:
    h = hashlib.sha256(" ".join(CFLAGS + DAQP_CFLAGS).encode())
    for name in daqp_sources():
        h.update(daqp_file("src", f"{name}.c").read_bytes())
    return h.hexdigest()[:16]


def build(directory: str | Path, target: str = "all", cache: str | Path | None = None,
          clock: bool = False, flags: tuple[str, ...] = ()) -> Path:  # fmt: skip
    """``make target`` in an export's ``directory`` (``all``: the static library,
    ``shared``: the shared one); ``clock`` builds with ``CLOCK=1``, ``flags`` go to
    slipwalk's own files (``SW_CFLAGS``). ``cache``: a folder that keeps DAQP's objects
    for the next build. Returns the library's path.

    Raises:
        ExportError: no ``cc`` or ``make``, or the build failed (the compiler's last lines).
    """
    if compiler() is None:
        raise ExportError("building a C export needs cc and make on the PATH")
    d = Path(directory)
    sub = "pic/daqp" if target == "shared" else "daqp"
    store = Path(cache) / f"{_daqp_key()}-{sub.replace('/', '-')}" if cache is not None else None
    objects = d / "build" / sub
    if store is not None and store.is_dir():
        objects.mkdir(parents=True, exist_ok=True)
        for o in store.glob("*.o"):
            shutil.copy(o, objects / o.name)  # newer than the sources: make keeps them
    args = ["make", "-s", target] + (["CLOCK=1"] if clock else [])
    if flags:
        args.append("SW_CFLAGS=" + " ".join(flags))
    _run(args, f"make {target} in {d}", cwd=d)
    if store is not None and not store.is_dir():
        tmp = store.with_name(f"{store.name}.{os.getpid()}")
        tmp.mkdir(parents=True, exist_ok=True)
        for o in objects.glob("*.o"):
            shutil.copy(o, tmp / o.name)
        try:
            tmp.rename(store)
        except OSError:  # another build filled it meanwhile
            shutil.rmtree(tmp, ignore_errors=True)
    return d / (SHARED if target == "shared" else LIBRARY)


def program(source: str | Path, directory: str | Path, out: str | Path,
            flags: tuple[str, ...] = ()) -> Path:  # fmt: skip
    """Compile the C program ``source`` against the export in ``directory`` (built first
    with [`build`][slipwalk.export.build.build]) with ``cc -std=c99 -Wall -Werror``; the
    executable's path."""
    d = Path(directory)
    args = ["cc", *CFLAGS, "-D_POSIX_C_SOURCE=199309L", f"-I{d}", str(source),
            str(d / LIBRARY), *flags, "-lm", "-o", str(out)]  # fmt: skip
    _run(args, f"compiling {Path(source).name}")
    return Path(out)


def run(executable: str | Path, stdin: str, *args: str) -> str:
    """Run a built program with ``stdin``; its standard output."""
    return _run([str(executable), *args], f"running {Path(executable).name}", stdin=stdin)

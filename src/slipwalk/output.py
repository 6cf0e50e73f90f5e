"""Writing results without losing anything a user wrote: checked folders, atomic files."""

from __future__ import annotations

import csv
import io
import json
import os
import secrets
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .errors import OutputError


def prepare_dir(path: str | Path, force: bool) -> Path:
    """Create ``path`` or accept it empty; a non-empty one only with ``force``.

    ``force`` overwrites the files slipwalk writes and leaves every other file alone.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"--out {p}: exists and is not a directory")
    if p.is_dir() and any(p.iterdir()) and not force:
        raise OutputError(
            f"--out {p}: directory is not empty; pass --force to overwrite slipwalk's files in it"
        )
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--out {p}: cannot create it ({exc.strerror})") from exc
    return p


MANIFEST = ".slipwalk-outputs"  # in a folder staged_dir wrote: the files it put there
_MANIFEST_HEAD = (
    "# The files slipwalk wrote in this folder. The next run into it with --force removes\n"
    "# those it does not write again; any file not listed here is left alone.\n"
)


@contextmanager
def staged_dir(path: str | Path, force: bool) -> Iterator[Path]:
    """A folder to write ``path``'s files into, moved into place only when the block ends.

    Checked as [`prepare_dir`][slipwalk.output.prepare_dir] before anything is written. The files go
    to a hidden temporary folder beside ``path``; on success they replace ``path``. An existing
    folder (with ``force``) then holds this block's files and every file slipwalk did not write:
    the files an earlier block wrote there (listed in its `MANIFEST`) that this one did not write
    again are removed, so the outputs of two runs never mix, and a file the user put there stays.
    If the block raises, is interrupted (Ctrl-C) or the process is terminated (the command line
    turns SIGTERM into an exit), the temporary folder is removed and ``path`` is untouched, so no
    half-written output is left behind.
    """
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise OutputError(f"--out {target}: exists and is not a directory")
    if target.is_dir() and any(target.iterdir()) and not force:
        raise OutputError(
            f"--out {target}: directory is not empty; pass --force to overwrite slipwalk's "
            "files in it"
        )
    made: list[Path] = []  # the missing folders above ``path``, removed again on failure
    try:
        _make_parents(target, made)
    except OSError as exc:
        _remove_empty(made)
        raise OutputError(f"--out {target}: cannot create it ({exc.strerror})") from exc
    # The name is chosen before the try, so that an interrupt arriving at any point after
    # the folder exists (even inside mkdir) finds the cleanup that removes it.
    work = target.parent / f".{target.name}.partial-{secrets.token_hex(6)}"
    try:
        try:
            work.mkdir()
        except OSError as exc:
            raise OutputError(f"--out {target}: cannot create it ({exc.strerror})") from exc
        yield work
        written = sorted(p.relative_to(work).as_posix() for p in work.rglob("*") if p.is_file())
        write_text(work / MANIFEST, _MANIFEST_HEAD + "".join(f"{f}\n" for f in written))
        if target.is_dir() and not any(target.iterdir()):
            target.rmdir()
        if not target.exists():
            os.replace(work, target)
        else:
            stale = _listed(target) - set(written)
            _merge(work, target)
            _remove_listed(target, stale)
    finally:
        try:
            _remove(work)
        finally:
            _remove_empty(made)  # those it made and left empty: the block failed


def _missing_parents(path: Path) -> tuple[list[Path], Path]:
    """The folders above ``path`` that do not exist (innermost first), and the nearest
    one that does (or the root)."""
    missing = []
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        missing.append(parent)
        parent = parent.parent
    return missing, parent


def _make_parents(path: Path, made: list[Path]) -> None:
    """Create the missing folders above ``path``, each appended to ``made`` as it is
    made (outermost first), so that a cleanup finds every one, even after an interrupt."""
    missing, _ = _missing_parents(path)
    for folder in reversed(missing):
        folder.mkdir()
        made.append(folder)


def _remove_empty(made: list[Path]) -> None:
    """Remove the folders of ``made`` that are empty, innermost first (an interrupt
    waits until it is done)."""
    interrupted = False
    for folder in reversed(made):
        while True:
            try:
                if folder.is_dir() and not any(folder.iterdir()):
                    folder.rmdir()
                break
            except KeyboardInterrupt:
                interrupted = True
            except OSError:
                break
    if interrupted:
        raise KeyboardInterrupt


def _listed(folder: Path) -> set[str]:
    """The files ``folder``'s `MANIFEST` lists, each inside ``folder`` (others ignored)."""
    try:
        text = (folder / MANIFEST).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return set()
    names = set()
    for line in text.splitlines():
        parts = Path(line).parts
        if line and not line.startswith("#") and ".." not in parts and not Path(line).is_absolute():
            names.add(Path(line).as_posix())
    names.discard(MANIFEST)
    return names


def _remove_listed(folder: Path, names: set[str]) -> None:
    """Remove the files ``names`` (relative to ``folder``) and the folders they leave empty."""
    root = folder.resolve()
    for name in sorted(names):
        p = folder / name
        if p.is_symlink() or not p.is_file() or not p.resolve().is_relative_to(root):
            continue  # gone, or replaced by something slipwalk did not write
        p.unlink()
        parent = p.parent
        while parent != folder and parent.is_dir() and not any(parent.iterdir()):
            parent.rmdir()
            parent = parent.parent


def _remove(path: Path) -> None:
    """Remove the folder ``path`` if it exists, finishing even if Ctrl-C comes meanwhile
    (the interrupt is raised again once it is gone)."""
    interrupted = False
    while path.exists():
        try:
            shutil.rmtree(path, ignore_errors=True)
        except KeyboardInterrupt:
            interrupted = True
    if interrupted:
        raise KeyboardInterrupt


def _merge(src: Path, dst: Path) -> None:
    """Move every file under ``src`` to the same place under ``dst`` (replacing it), the
    `MANIFEST` last."""
    for item in sorted(src.rglob("*"), key=lambda p: p == src / MANIFEST):
        if item.is_file():
            to = dst / item.relative_to(src)
            to.parent.mkdir(parents=True, exist_ok=True)
            os.replace(item, to)


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def prepare_file(path: str | Path, force: bool, option: str = "--out") -> Path:
    """Accept ``path`` for a new file (its folder is made when the file is written); an
    existing one only with ``force``. ``option`` names the command-line option in the messages ("": none, the
    file is a positional argument)."""
    p = Path(path)
    shown = f"{option} {p}" if option else str(p)
    if p.is_dir():
        raise OutputError(f"{shown}: is a directory; give a file name")
    if p.exists() and not force:
        raise OutputError(f"{shown}: file exists; pass --force to overwrite it")
    # the folder takes files: found out now, not after the work; a missing folder is made
    # only when the file is written (an interrupted command leaves no empty folder)
    _, folder = _missing_parents(p)
    if not folder.is_dir():
        raise OutputError(f"{shown}: cannot create its folder ({folder} is not a directory)")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".slipwalk.", suffix=".probe")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"{shown}: cannot write it ({exc.strerror})") from exc
    return p


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, rename)."""
    p = Path(path)
    made: list[Path] = []
    try:
        _make_parents(p, made)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as exc:
        _remove_empty(made)
        raise OutputError(f"{p}: cannot write it ({exc.strerror})") from exc
    except BaseException:
        _remove_empty(made)
        raise
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, _mode(p))  # mkstemp makes 0600; give what a plain open() would
        os.replace(tmp, p)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        _remove_empty(made)
        raise OutputError(f"{p}: cannot write it ({exc.strerror})") from exc
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        _remove_empty(made)
        raise
    return p


def _mode(p: Path) -> int:
    """The file's current permissions, or those the umask gives a new file."""
    try:
        return p.stat().st_mode & 0o777
    except FileNotFoundError:
        return 0o666 & ~_umask()


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` as UTF-8, atomically (see
    [`write_bytes`][slipwalk.output.write_bytes])."""
    return write_bytes(path, text.encode("utf-8"))


def _cell(v: Any) -> Any:
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.10g}"
    if isinstance(v, np.integer):
        return int(v)
    return v


def write_csv(
    path: str | Path, columns: Mapping[str, Any], order: Sequence[str] | None = None
) -> Path:
    """Columns of equal length as CSV with a header row."""
    names = list(order) if order is not None else list(columns)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for row in zip(*(columns[n] for n in names)):
        w.writerow([_cell(v) for v in row])
    return write_text(path, buf.getvalue())


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def json_safe(o: Any) -> Any:
    """``o`` with every NaN or infinite float replaced by None (JSON has no NaN)."""
    if isinstance(o, (float, np.floating)):
        return float(o) if np.isfinite(o) else None
    if isinstance(o, dict):
        return {k: json_safe(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [json_safe(v) for v in o]
    if isinstance(o, np.ndarray):
        return json_safe(o.tolist())
    return o


def write_json(path: str | Path, data: Any) -> Path:
    """Strict JSON (a NaN becomes null), written atomically."""
    text = json.dumps(json_safe(data), indent=2, default=_json_default, allow_nan=False)
    return write_text(path, text + "\n")


@contextmanager
def streamed_json(path: str | Path, head: Mapping[str, Any], key: str) -> Iterator[Any]:
    """A JSON object ``{**head, key: [items...], **tail}`` written as it comes.

    Yields ``(add, tail)``: ``add(item)`` appends one item to the list (memory stays
    flat however many), ``tail`` is a dict filled before the block ends. The file is
    written beside ``path`` and moved there only when the block ends without error, so
    an interrupted run leaves nothing half-written.
    """
    p = Path(path)
    made: list[Path] = []
    try:
        _make_parents(p, made)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except BaseException:
        _remove_empty(made)
        raise
    dump = lambda o: json.dumps(json_safe(o), default=_json_default, allow_nan=False)  # noqa: E731
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write("{\n" + "".join(f"{json.dumps(k)}: {dump(v)},\n" for k, v in head.items()))
            f.write(f"{json.dumps(key)}: [")
            first = [True]

            def add(item: Any) -> None:
                f.write(("\n  " if first[0] else ",\n  ") + dump(item))
                first[0] = False

            tail: dict[str, Any] = {}
            yield add, tail
            f.write("\n]" + "".join(f",\n{json.dumps(k)}: {dump(v)}" for k, v in tail.items()))
            f.write("\n}\n")
        os.chmod(tmp, _mode(p))
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        _remove_empty(made)
        raise


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """A CSV written by [`write_csv`][slipwalk.output.write_csv], numeric columns as float
    arrays."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    out: dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        col = [r[i] for r in body]
        try:
            out[name] = np.array([float(c) for c in col])
        except ValueError:
            out[name] = np.array(col, dtype=object)
    return out

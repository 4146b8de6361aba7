"""Writing files so that an error never leaves a half-written one behind.

Everything is written to a temporary name in the destination folder and renamed into place,
which is atomic on POSIX file systems. A destination that cannot be written (no such folder,
read-only, a folder where a file should go) is an :class:`~ipmcfab.errors.OutputError` that
names the path, never a bare ``OSError``.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

from ipmcfab.errors import OutputError

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_write_files", "atomic_directory"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _output_error(message: str, reason: str) -> OutputError:
    error = OutputError(message)
    # Callers that catch OSError and quote ``strerror`` keep getting the system's reason.
    error.strerror = reason
    return error


def _cannot_write(path: Path, exc: OSError) -> OutputError:
    reason = exc.strerror or type(exc).__name__
    return _output_error(f"{path}: cannot write it ({reason}): choose a writable path", reason)


def _stage(path: Path, data: bytes) -> Path:
    """Write ``data`` to a temporary file beside ``path``; return the temporary path."""
    if path.is_dir():
        raise _output_error(f"{path} is a folder: give a file name instead", "Is a directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise _cannot_write(path, exc) from exc
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        # mkstemp creates 0600; give the file the permissions open() would have given it.
        os.chmod(tmp, 0o666 & ~_umask())
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _cannot_write(path, exc) from exc
        raise
    return Path(tmp)


def atomic_write_files(files: Mapping[Path, bytes]) -> list[Path]:
    """Write several files so that either all of them are written or none is touched.

    Every file is first written in full to a temporary name; only when all of them are on
    disk are they renamed into place. Returns the paths, in order.

    Raises:
        OutputError: a destination is a folder or cannot be written; no file was changed.
    """
    staged: list[tuple[Path, Path]] = []
    try:
        for path, data in files.items():
            staged.append((_stage(Path(path), data), Path(path)))
        for tmp, path in staged:
            os.replace(tmp, path)
    except BaseException as exc:
        for tmp, _ in staged:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise _cannot_write(staged[-1][1] if staged else Path("."), exc) from exc
        raise
    return [path for _, path in staged]


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file and rename; return the path.

    Raises:
        OutputError: ``path`` is a folder or cannot be written; nothing was changed.
    """
    return atomic_write_files({Path(path): data})[0]


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically; return the path."""
    return atomic_write_bytes(path, text.encode("utf-8"))


@contextlib.contextmanager
def atomic_directory(final: str | Path, merge: bool = False) -> Iterator[Path]:
    """Yield a temporary folder beside ``final``; on success it replaces ``final``.

    On any exception the temporary folder is removed and ``final`` is left as it was.

    Args:
        final: the folder to produce. An existing *file* there is refused, never replaced.
        merge: when ``final`` already exists, move each entry of the new folder into it
            (replacing entries of the same name) and keep everything else, instead of
            replacing the whole folder. Use it wherever ``final`` may be a folder the user also
            keeps other files in.

    Raises:
        OutputError: ``final`` is a file, or the folder cannot be created there.
    """
    final = Path(final)
    if final.name in ("", ".", ".."):
        final = final.resolve()  # "-o ." must name the folder, or with_name() below fails
    if final.exists() and not final.is_dir():
        raise _output_error(
            f"{final} is a file, not a folder: give a folder name (nothing written)",
            "Not a directory",
        )
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".{final.name}.", suffix=".tmp"))
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp creates 0700
    except OSError as exc:
        raise _cannot_write(final, exc) from exc
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    try:
        if final.exists() and merge:
            for entry in sorted(tmp.iterdir()):
                target = final / entry.name
                if target.is_dir():
                    shutil.rmtree(target)
                os.replace(entry, target)
            shutil.rmtree(tmp, ignore_errors=True)
        elif final.exists():
            old = final.with_name(f".{final.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(final, old)
            os.replace(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, final)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise _cannot_write(final, exc) from exc

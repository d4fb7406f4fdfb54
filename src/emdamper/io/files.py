"""Reading input files and writing outputs, the same way for every format.

* Inputs: :func:`read_text` reads every input file (devices, machines,
  vehicles, records, measurements), so each kind refuses a missing file, a
  directory or text that is not UTF-8 with the same one-line message.
* Outputs: every output is written to a temporary name in the target
  directory and then renamed, so a reader never sees a half-written file;
  an existing file or a non-empty directory is replaced only when ``force``
  is given.
"""

from __future__ import annotations

import csv
import glob
import io
import math
import os
import shutil
import stat
import tempfile
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from emdamper.errors import InputError

#: The largest input file read [bytes]: a record of some ten million rows.
MAX_INPUT_BYTES = 1_000_000_000

__all__ = [
    "MAX_INPUT_BYTES",
    "check_new_file",
    "check_output_directory",
    "csv_header",
    "csv_rows",
    "parse_float",
    "parse_toml",
    "read_text",
    "write_bytes",
    "write_files",
    "write_text",
]


def csv_rows(text: str, source: str) -> list[tuple[int, list[str]]]:
    """The rows of a CSV input file, numbered from 1.

    Parameters
    ----------
    text : str
        The file's text.
    source : str
        Where it came from, to start messages.

    Returns
    -------
    list of (int, list of str)
        Line number and cells of each row.

    Raises
    ------
    InputError
        For text the csv module cannot split (a cell over its field limit,
        an unclosed quote at the end, a NUL byte).

    """
    try:
        return list(enumerate(csv.reader(io.StringIO(text)), 1))
    except csv.Error as error:
        raise InputError(f"{source}: not valid CSV: {error}") from None


def csv_header(cells: list[str], units: Mapping[str, str], source: str) -> dict[str, int]:
    """The columns of a CSV header ``name [unit]``, each unit checked.

    Parameters
    ----------
    cells : list of str
        The header's cells.
    units : mapping of str to str
        The unit each known column must be in (its bracket may be left out).
    source : str
        Where the file came from, to start messages.

    Returns
    -------
    dict of str to int
        Name -> column index, for every column (known or not).

    Raises
    ------
    InputError
        For a known column in another unit (``frequency_hz [kHz]``: units are
        not converted, so a wrong one would be read as if right), or a name
        that appears twice.

    """
    columns: dict[str, int] = {}
    for index, cell in enumerate(cells):
        name, bracket, rest = cell.strip().partition("[")
        name = name.strip()
        if name in units and bracket:
            unit = rest.rstrip().removesuffix("]").strip()
            if unit != units[name]:
                # A quoted cell may hold a line break: the message stays one line.
                shown = f"[{unit}]" if unit.isprintable() else repr(unit)
                raise InputError(
                    f"{source}, line 1, column {name}: unit {shown} given, "
                    f"{name} must be in [{units[name]}]"
                )
        if name in columns:
            raise InputError(f"{source}, line 1: column {name} appears twice")
        columns[name] = index
    return columns


def parse_float(text: str) -> float:
    """A number written in a file, refusing one too large for a float.

    ``float("1e400")`` is ``inf``: a leak written as 1e400 N s/m would turn
    a device silently rigid. Infinity is accepted only written as such
    (``inf``), where the reader's range check allows it.

    Parameters
    ----------
    text : str
        The number as written.

    Returns
    -------
    float
        Its value.

    Raises
    ------
    InputError
        When a finite number overflows.
    ValueError
        When ``text`` is not a number (as ``float()``).

    """
    value = float(text)
    if math.isinf(value) and "inf" not in text.lower():
        raise InputError(
            f"the number {text.strip()} is too large for a float (at most 1.8e308); "
            "write inf where an infinite value is meant"
        )
    return value


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parse a TOML input file strictly.

    Parameters
    ----------
    text : str
        The file's text.
    source : str
        Where it came from, to start messages.

    Returns
    -------
    dict
        The document.

    Raises
    ------
    InputError
        For invalid TOML, a number too large for a float (:func:`parse_float`)
        or nesting too deep to parse.

    """
    try:
        return tomllib.loads(text, parse_float=parse_float)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{source}: not valid TOML: {error}") from None
    except InputError as error:
        raise InputError(f"{source}: {error}") from None
    except RecursionError:
        raise InputError(f"{source}: not valid TOML: nested too deeply") from None


def read_text(path: str | os.PathLike[str], kind: str) -> str:
    """The text of an input file, decoded as UTF-8.

    Parameters
    ----------
    path : path
        The file.
    kind : str
        What the file holds (``"device"``, ``"record"``, ...), for messages.

    Returns
    -------
    str
        Its text.

    Raises
    ------
    InputError
        ``cannot read <kind> file '<path>': <reason>`` when it is missing, a
        directory, not a regular file (a device, a FIFO), larger than
        :data:`MAX_INPUT_BYTES` or unreadable; ``<kind> file '<path>' is not UTF-8 text``
        when it cannot be decoded.

    """
    path = Path(path)
    try:
        # A device (/dev/zero) would be read forever and a FIFO block until
        # someone writes: only a regular file of sensible size is read.
        status = path.stat()
        if path.exists() and not stat.S_ISREG(status.st_mode) and not path.is_dir():
            raise InputError(f"cannot read {kind} file {str(path)!r}: not a regular file")
        if status.st_size > MAX_INPUT_BYTES:
            raise InputError(
                f"cannot read {kind} file {str(path)!r}: {status.st_size:.3g} bytes, more than "
                f"the {MAX_INPUT_BYTES:.0e} an input file may have"
            )
        return path.read_text(encoding="utf-8")
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise InputError(f"cannot read {kind} file {str(path)!r}: {reason}") from None
    except UnicodeDecodeError as error:
        raise InputError(
            f"{kind} file {str(path)!r} is not UTF-8 text (byte {error.start} is not valid UTF-8)"
        ) from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _cannot_write(path: Path, error: OSError) -> InputError:
    reason = error.strerror or type(error).__name__
    return InputError(f"cannot write {str(path)!r}: {reason}")


def _remove_leftovers(path: Path) -> None:
    # A run killed outright (SIGKILL) leaves its temporary file or staging
    # directory beside the target, under our prefix: the next write of the
    # same target removes them.
    for stale in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
        if stale.is_dir():
            shutil.rmtree(stale, ignore_errors=True)
        else:
            stale.unlink(missing_ok=True)


def _replace_atomically(path: Path, data: bytes) -> None:
    try:
        _remove_leftovers(path)
        handle, temporary = tempfile.mkstemp(
            dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"
        )
    except OSError as error:
        raise _cannot_write(path, error) from None
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        # mkstemp creates 0600; give the file the permissions open() would.
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException as error:
        Path(temporary).unlink(missing_ok=True)
        if isinstance(error, OSError):
            raise _cannot_write(path, error) from None
        raise


def check_new_file(path: str | os.PathLike[str], force: bool = False) -> Path:
    """Check that :func:`write_bytes` may write ``path``, before any work is done.

    Parameters
    ----------
    path : str or path
        The file.
    force : bool
        Allow replacing an existing file.

    Returns
    -------
    pathlib.Path
        The path.

    Raises
    ------
    InputError
        If it exists (without ``force``), is a directory, or its directory
        does not exist.

    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{str(path)!r} is a directory; give a file name")
    if path.exists() and not force:
        raise InputError(f"{str(path)!r} exists; use --force to overwrite it")
    if not path.parent.is_dir():
        raise InputError(f"directory {str(path.parent)!r} of {str(path)!r} does not exist")
    return path


def write_text(path: str | os.PathLike[str], text: str, force: bool = False) -> Path:
    """Write one UTF-8 text file atomically, with the rules of :func:`write_bytes`.

    Parameters
    ----------
    path : str or path
        The file.
    text : str
        Its content.
    force : bool
        Replace an existing file.

    Returns
    -------
    pathlib.Path
        The file written.

    """
    return write_bytes(path, text.encode("utf-8"), force)


def write_bytes(path: str | os.PathLike[str], data: bytes, force: bool = False) -> Path:
    """Write one file atomically.

    Parameters
    ----------
    path : str or path
        The file.
    data : bytes
        Its content.
    force : bool
        Replace an existing file.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    InputError
        If the file exists and ``force`` is false, is a directory, its
        directory does not exist (:func:`check_new_file`), or the system
        refuses the write (read-only, full). Nothing is written then.

    """
    path = check_new_file(path, force)
    _replace_atomically(path, data)
    return path


def check_output_directory(directory: str | os.PathLike[str], force: bool = False) -> Path:
    """Check that :func:`write_files` may write into ``directory``, before any work is done.

    Parameters
    ----------
    directory : path
        The output directory.
    force : bool
        Allow a non-empty directory.

    Returns
    -------
    pathlib.Path
        The directory.

    Raises
    ------
    InputError
        If it exists and is not a directory, is not empty (without
        ``force``), or its parent does not exist.

    """
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise InputError(f"output {str(directory)!r} exists and is not a directory")
    if directory.is_dir():
        if any(directory.iterdir()) and not force:
            raise InputError(
                f"output directory {str(directory)!r} is not empty; use --force to write into it"
            )
    elif not directory.parent.is_dir():
        raise InputError(
            f"parent directory {str(directory.parent)!r} of {str(directory)!r} does not exist"
        )
    return directory


def write_files(
    directory: str | os.PathLike[str], files: Mapping[str, bytes], force: bool = False
) -> Path:
    """Write a set of files into ``directory``, all or nothing.

    A new or empty directory is filled under a temporary name and renamed
    into place, so it appears complete or not at all. A directory with files
    in it needs ``force``; each file is then replaced atomically.

    Parameters
    ----------
    directory : path
        The output directory.
    files : Mapping[str, bytes]
        Relative file name -> content (everything is rendered before any
        file is written).
    force : bool
        Allow writing into a non-empty directory, replacing files of the same
        names.

    Returns
    -------
    pathlib.Path
        The directory written.

    Raises
    ------
    InputError
        If the directory is not empty (without ``force``), is a file, or its
        parent does not exist (:func:`check_output_directory`).

    """
    directory = check_output_directory(directory, force)
    if directory.is_dir() and any(directory.iterdir()):
        # --force into a full directory: each file replaced atomically.
        for name, data in files.items():
            _replace_atomically(directory / name, data)
        return directory
    try:
        _remove_leftovers(directory)
        staging = Path(
            tempfile.mkdtemp(dir=directory.parent, prefix=f".{directory.name}.", suffix=".tmp")
        )
    except OSError as error:
        raise _cannot_write(directory, error) from None
    try:
        for name, data in files.items():
            (staging / name).write_bytes(data)
        os.chmod(staging, 0o777 & ~_umask())
        # rename(2) replaces an empty directory in one step: a new or an
        # empty target gets every file or none.
        os.replace(staging, directory)
    except BaseException as error:
        shutil.rmtree(staging, ignore_errors=True)
        if isinstance(error, OSError):
            raise _cannot_write(directory, error) from None
        raise
    return directory

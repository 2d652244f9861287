"""One guard for the outputs of a command: never overwrite an input, never leave a partial output.

Every ``lfcs`` command (and every plugin command, see ``docs/plugins.md``)
declares its inputs and outputs to an :class:`OutputGuard` before doing any
work::

    guard = OutputGuard(inputs=[plan, layer_config], outputs={"-o": output})
    guard.check()                      # exit 2, one line, before any work
    ...                                # read, compute
    with guard.staged() as tmp:        # all outputs published together
        write_map(linemap, tmp[output])

:meth:`OutputGuard.check` refuses, with :class:`~lfcs.errors.InputError`
naming the output:

* an output that resolves to an input: same path, a symbolic link to it, or
  a hard link (same ``st_dev``/``st_ino``), including an input's sidecars
  (the PGM named by a map_server YAML, every file of a ROS 2 bag directory);
* an output inside an input directory (a ROS 2 bag), or two outputs that
  are the same file;
* a destination that cannot be written: missing directory, a directory
  or a non-regular file (device, FIFO) in its place, a directory where no
  file can be created (probed by creating and removing a temporary file).

:meth:`OutputGuard.staged` yields one temporary path per output (same
directory, same suffix, so writers choosing a format by suffix still work);
when the block succeeds every temporary is renamed onto its target, when it
raises all of them are removed: a failure leaves no output at all.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from lfcs.errors import InputError

__all__ = ["OutputGuard", "input_files", "map_yaml_sidecars", "check_writable"]

#: Directory inputs (ROS 2 bags) are expanded to at most this many files.
MAX_DIR_FILES = 10_000


def map_yaml_sidecars(path: Path) -> list[Path]:
    """The image a map_server YAML names (``image: map.pgm``), or ``[]``.

    Parameters
    ----------
    path : Path
        A ``.yaml``/``.yml`` file; anything unreadable gives ``[]`` (the
        reader reports it later, with its own message).
    """
    try:
        if path.stat().st_size > 1_000_000:
            return []
        text = path.read_text("utf-8")
    except (OSError, UnicodeDecodeError):
        return []
    for line in text.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip() == "image":
            name = value.split("#")[0].strip().strip("'\"")
            if name:
                return [path.parent / name]
    return []


def input_files(path) -> list[Path]:
    """``path`` and the files it brings along (sidecars, a bag directory's files)."""
    path = Path(path)
    out = [path]
    if path.is_dir():
        with contextlib.suppress(OSError):
            for k, child in enumerate(sorted(path.rglob("*"))):
                if k >= MAX_DIR_FILES:
                    break
                if child.is_file():
                    out.append(child)
    elif path.suffix.lower() in (".yaml", ".yml"):
        out += map_yaml_sidecars(path)
    return out


def _identity(path: Path):
    """``(st_dev, st_ino)`` of an existing file (following links), else ``None``."""
    try:
        st = path.stat()
    except (OSError, ValueError):
        return None
    return st.st_dev, st.st_ino


def _resolved(path: Path) -> Path:
    try:
        return path.resolve()
    except (OSError, RuntimeError):  # symlink loop
        return path.absolute()


def check_writable(path, option: str | None = None) -> None:
    """Fail (one-line :class:`InputError` naming ``path``) if ``path`` cannot be written.

    Parameters
    ----------
    path : str or Path
        The file to be created or replaced.
    option : str, optional
        The option that named it (``"--json"``), for the message.
    """
    path = Path(path)
    what = f"{option} output" if option else "output"
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise InputError(path, f"{what} directory {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise InputError(path, f"{what} directory {str(parent)!r} is not a directory")
    try:
        st = path.lstat() if path.is_symlink() and not path.exists() else path.stat()
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise InputError(path, f"{what} cannot be written: {exc.strerror or exc}") from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise InputError(path, f"{what} path is a directory")
    if st is not None and not stat.S_ISREG(st.st_mode) and not stat.S_ISLNK(st.st_mode):
        raise InputError(path, f"{what} exists and is not a regular file (device, FIFO or socket)")
    try:
        fd, probe = tempfile.mkstemp(prefix=".lfcs-probe.", dir=parent)
    except OSError as exc:
        raise InputError(path, f"{what} cannot be written in {str(parent)!r}: "
                               f"{exc.strerror or exc}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)


class OutputGuard:
    """The inputs and outputs of one command invocation.

    Parameters
    ----------
    inputs : iterable of str or Path or None
        Every file or directory the command reads (``None`` entries are
        ignored); sidecars are added by :func:`input_files`.
    outputs : mapping of option name -> Path or None, or iterable of Path
        Every file the command may write (``None`` entries are ignored).
    directories : mapping of option name -> Path or None, or iterable of Path
        Output directories (``extract --png DIR``): created by
        :meth:`staged` when missing, removed again if the command fails.
        Files written into them must also be listed in ``outputs``.
    """

    def __init__(self, inputs=(), outputs=(), directories=()):
        self.inputs = [Path(p) for p in inputs if p is not None]
        items = outputs.items() if hasattr(outputs, "items") else ((None, p) for p in outputs)
        self.outputs = [(opt, Path(p)) for opt, p in items if p is not None]
        items = (directories.items() if hasattr(directories, "items")
                 else ((None, p) for p in directories))
        self.directories = [(opt, Path(p)) for opt, p in items if p is not None]

    def add_output(self, path, option: str | None = None) -> None:
        """Declare one more output (before :meth:`check`)."""
        self.outputs.append((option, Path(path)))

    @property
    def paths(self) -> list[Path]:
        """The declared outputs, in order."""
        return [p for _, p in self.outputs]

    def check(self) -> "OutputGuard":
        """Refuse outputs that are inputs, duplicates or unwritable; returns ``self``."""
        files = [f for p in self.inputs for f in input_files(p)]
        ids = {_identity(f): f for f in files if _identity(f) is not None}
        names = {_resolved(f): f for f in files}
        dirs = [_resolved(p) for p in self.inputs if p.is_dir()]
        seen = {}
        for option, out in self.outputs:
            what = f"{option} output" if option else "the output"
            real = _resolved(out)
            hit = names.get(real) or ids.get(_identity(out))
            if hit is not None:
                raise InputError(out, f"{what} would overwrite the input {str(hit)!r} "
                                      "(same file); choose another output path")
            for d in dirs:
                if real == d or d in real.parents:
                    raise InputError(out, f"{what} is inside the input directory {str(d)!r}")
            if real in seen:
                raise InputError(out, f"{what} is also the {seen[real]}: give each output "
                                      "its own path")
            seen[real] = f"{option} output" if option else "another output"
            if not any(out.parent == d for _, d in self.directories):
                check_writable(out, option)
        for option, d in self.directories:
            _check_directory(d, option)
        return self

    @contextlib.contextmanager
    def staged(self):
        """Yield ``{target: temporary path}``; publish all on success, none on error.

        A command that ends up not writing a declared output deletes its key
        from the dict; its temporary file is then removed, not published.
        """
        temps, made = {}, []
        try:
            for _, d in self.directories:
                if not d.exists():
                    d.mkdir()
                    made.append(d)
            for target in self.paths:
                if target not in temps:
                    fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix,
                                               dir=target.parent if str(target.parent) else ".")
                    os.close(fd)
                    temps[target] = Path(tmp)
            kept = dict(temps)
            yield kept
            for target, tmp in temps.items():
                if target in kept:
                    os.chmod(tmp, 0o644)
                    os.replace(tmp, target)
                else:
                    os.unlink(tmp)
        except BaseException as exc:
            for tmp in temps.values():
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
            for d in reversed(made):
                with contextlib.suppress(OSError):
                    d.rmdir()
            if isinstance(exc, OSError):  # name the output, not its temporary file
                raise InputError(_target_of(exc.filename, temps),
                                 f"cannot be written: {exc.strerror or exc}") from None
            raise


def _target_of(filename, temps: dict):
    """The declared output whose temporary (or a file beside it) an OS error names."""
    if filename is None:
        return next(iter(temps), None)
    name = Path(str(filename))
    for target, tmp in temps.items():
        if name == tmp or name == target or (name.parent == tmp.parent and tmp.name in name.name):
            return target
    return name


def _check_directory(path: Path, option: str | None) -> None:
    """An output directory: an existing writable directory, or creatable."""
    what = f"{option} output" if option else "output"
    if path.exists() and not path.is_dir():
        raise InputError(path, f"{what} directory exists and is not a directory")
    if path.is_dir():
        check_writable(path / "probe", option)
    else:
        check_writable(path, option)

"""The files a command reads and writes, declared once, checked before any work.

A command declares each path option with one of three argparse types: :func:`input_path`
(a file or folder it only reads), :func:`output_path` (one it writes) or
:func:`update_path` (one it reads and writes in place: a history database, the result
store). The value parses to an :class:`InputPath`, :class:`OutputPath` or
:class:`UpdatePath` (a ``str``), and ``famsec`` checks every declared path of the parsed
command line with :func:`check_distinct` before the command runs: no command writes over
one of its own inputs, or writes two outputs to one file. Paths are compared after
resolving symbolic links (``os.path.realpath``) and, for files that exist, by device and
inode (so hard links are caught too). ``famsec`` leaves the declared paths in
``args._paths``; a command that learns more paths later (the files named inside ``famsec
run``'s assessment) checks them together with those, before any work.

Two inputs naming the same file are allowed (reading a file twice harms nothing). The
result store's own folders (:func:`~famsec_core.store.entry_folders` of
:func:`store_folder`'s path, or of the default store a command with a ``--store`` option
uses when none is given: :func:`implicit_paths`) are famsec's alone: no other written
path, file or folder, may lie in them, where it would replace an entry.
:func:`check_writable`, also run before the command, refuses a written path whose folder
cannot be written (read-only, ``/proc``) or that lies under a regular file, so such an
error comes before the work, not after it.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Literal

import attrs

from ..errors import FamsecError
from ..store import STORE_ENV, default_root, entry_folders

__all__ = ["PathRole", "InputPath", "OutputPath", "UpdatePath", "StoreFolder", "input_path",
           "output_path", "update_path", "store_folder", "NamedPath", "PathClashError",
           "declared_paths", "implicit_paths", "check_distinct", "check_writable",
           "UnwritablePathError"]

#: What a command does with a path: reads it, writes it, or both.
PathRole = Literal["input", "output", "update"]


class InputPath(str):
    """A path the command only reads."""

    role: PathRole = "input"


class OutputPath(str):
    """A path the command writes (creating or replacing it)."""

    role: PathRole = "output"


class UpdatePath(str):
    """A path the command reads and writes in place (a history database, a store)."""

    role: PathRole = "update"


class StoreFolder(UpdatePath):
    """The result store's folder: read and written in place, and famsec's alone."""

    managed = True


def input_path(text: str) -> InputPath:
    """argparse ``type=`` of an option naming a file or folder the command reads."""
    return InputPath(text)


def output_path(text: str) -> OutputPath:
    """argparse ``type=`` of an option naming a file or folder the command writes."""
    return OutputPath(text)


def update_path(text: str) -> UpdatePath:
    """argparse ``type=`` of an option naming a file or folder read and written in place."""
    return UpdatePath(text)


def store_folder(text: str) -> StoreFolder:
    """argparse ``type=`` of a ``--store`` option: the result store's folder."""
    return StoreFolder(text)


class PathClashError(FamsecError):
    """Two of a command's paths name one file and at least one of them is written."""


class UnwritablePathError(FamsecError):
    """A path the command writes lies in a folder it may not write, or under a file."""


@attrs.frozen
class NamedPath:
    """One path of a command: the option that gave it, the path and what is done with it."""

    option: str
    path: str
    role: PathRole
    #: The result store's folder: nothing else is written in its own folders.
    managed: bool = False
    #: Given on the command line (False: a default the command uses, such as the store).
    declared: bool = True


def _option_name(parser: argparse.ArgumentParser, dest: str) -> str:
    for action in _actions(parser):
        if action.dest == dest:
            return action.option_strings[-1] if action.option_strings else action.metavar \
                if isinstance(action.metavar, str) else dest
    return "--" + dest.replace("_", "-")


def _actions(parser: argparse.ArgumentParser) -> Iterator[argparse.Action]:
    for action in parser._actions:
        yield action
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _actions(sub)


def declared_paths(args: argparse.Namespace, parser: argparse.ArgumentParser | None = None
                   ) -> list[NamedPath]:
    """Every declared path in the parsed ``args`` (values of the three path types, alone
    or in a list), with the option that gave it (named from ``parser`` when given)."""
    out: list[NamedPath] = []
    for dest, value in sorted(vars(args).items()):
        values = value if isinstance(value, list | tuple) else [value]
        for item in values:
            if isinstance(item, InputPath | OutputPath | UpdatePath):
                option = _option_name(parser, dest) if parser is not None else dest
                out.append(NamedPath(option, str(item), item.role,
                                     managed=isinstance(item, StoreFolder)))
    return out


def implicit_paths(args: argparse.Namespace) -> list[NamedPath]:
    """The default result store of a command with a ``--store`` option given none (and
    not ``--no-store``), to be checked with the declared paths by :func:`check_distinct`."""
    if not hasattr(args, "store") or args.store is not None or getattr(args, "no_store",
                                                                        False):
        return []
    source = f"${STORE_ENV}" if os.environ.get(STORE_ENV) else "the default store"
    return [NamedPath(source, str(default_root()), "update", managed=True, declared=False)]


def _identity(path: str) -> tuple[str, tuple[int, int] | None]:
    real = os.path.realpath(os.path.expanduser(path))
    try:
        st = os.stat(real)
    except OSError:
        return real, None
    return real, (st.st_dev, st.st_ino)


def _same(a: tuple[str, tuple[int, int] | None], b: tuple[str, tuple[int, int] | None]
          ) -> bool:
    return a[0] == b[0] or (a[1] is not None and a[1] == b[1])


def check_distinct(paths: Iterable[NamedPath]) -> None:
    """Raise :class:`PathClashError` when two paths name one file (after resolving links)
    and at least one of them is written (an output or an update)."""
    seen: list[tuple[NamedPath, tuple[str, tuple[int, int] | None]]] = []
    for p in paths:
        ident = _identity(p.path)
        for q, q_ident in seen:
            if (p.role != "input" or q.role != "input") and _same(ident, q_ident):
                written = q if q.role != "input" else p
                raise PathClashError(
                    f"{q.option} {q.path!r} and {p.option} {p.path!r} name the same file "
                    f"({ident[0]}), and {written.option} writes it: give each its own file")
            _check_outside((p, ident[0]), (q, q_ident[0]))
            _check_outside((q, q_ident[0]), (p, ident[0]))
        seen.append((p, ident))


def _check_outside(inner: tuple[NamedPath, str], folder: tuple[NamedPath, str]) -> None:
    """PathClashError if ``inner`` (a path, its resolved form), a file or a folder, is
    written in one of the managed ``folder``'s own folders (:func:`entry_folders`: where the
    store keeps its entries); a path beside them, or in a user's folder there, is left."""
    (p, real), (f, f_real) = inner, folder
    if not f.managed or p.role == "input":
        return
    here, root = Path(real), Path(f_real)
    if here == root or not here.is_relative_to(root):
        return
    top = here.relative_to(root).parts[0]
    if top in entry_folders(root):
        shown = "" if os.path.abspath(f.path) == f_real else f" ({f_real})"
        raise PathClashError(f"{p.option} {p.path!r} lies in {top!r} of {f.option} "
                             f"{f.path!r}{shown}, a folder where the result store keeps its "
                             "entries: write it elsewhere")


def check_writable(paths: Iterable[NamedPath]) -> None:
    """FamsecError for a written path (output or update) that cannot be created: its
    nearest existing ancestor is a regular file, or a folder this process may not write.
    """
    for p in paths:
        if p.role == "input" or not p.declared:
            continue
        target = os.path.abspath(os.path.expanduser(p.path))
        here = target if os.path.isdir(target) else os.path.dirname(target)
        while here and not os.path.exists(here):
            parent = os.path.dirname(here)
            if parent == here:
                break
            here = parent
        if os.path.exists(here) and not os.path.isdir(here):
            raise UnwritablePathError(f"{p.option} {p.path!r}: {here!r} is a file, not a "
                                      "folder, so nothing can be written under it")
        if os.path.isdir(here) and not os.access(here, os.W_OK | os.X_OK):
            raise UnwritablePathError(f"{p.option} {p.path!r}: folder {here!r} is not "
                                      "writable")

"""The crash-test data shipped with crashrecon, and where data paths are looked up.

The package folder holds real NHTSA data (US-government work, public domain;
see ``README.md`` here): ``nhtsa/v10146`` and ``nhtsa/v07292`` (EV5 metadata
and gzip-compressed channel files, trimmed to the channels crashrecon uses)
and ``crush/nhtsa_frontal_barrier_crush_subset.csv``; ``vehicles/`` holds the
stiffness database derived from it (read by :mod:`crashrecon.vehicles`).

A relative data path — a case file's ``data:`` or the argument of
``crashrecon pulse`` — is looked up, in this order, beside the case file, in
the working directory, in each folder of ``$CRASHRECON_DATA``
(``os.pathsep``-separated) and last in the shipped data, so that
``crashrecon pulse nhtsa/v10146`` works on a fresh install. Nothing outside
these places is searched.
"""

from __future__ import annotations

import os
from pathlib import Path

from crashrecon.errors import DataFileError, excerpt, shorten

__all__ = [
    "DATA_ENV",
    "SHIPPED_DATA",
    "data_candidates",
    "not_found_message",
    "resolve_data",
    "shipped_data",
]

#: Environment variable naming further data folders (``os.pathsep``-separated).
DATA_ENV = "CRASHRECON_DATA"

#: The folder of the shipped data (inside the installed package).
SHIPPED_DATA = Path(__file__).resolve().parent


def path_exists(path: Path) -> bool:
    """``path.exists()``, but False for a name the system cannot look up (a component
    longer than the file system allows raises ``OSError`` in ``Path.exists``)."""
    try:
        return path.exists()
    except OSError:
        return False


def shipped_data(relative: str | Path) -> Path:
    """A path inside the shipped data, e.g. ``shipped_data("nhtsa/v10146")``.

    Raises
    ------
    DataFileError
        Nothing is shipped under that name.
    """
    p = SHIPPED_DATA / relative
    if not p.exists():
        raise DataFileError(f"{relative}: not in the shipped data ({SHIPPED_DATA})")
    return p


def data_candidates(text: str | Path, case_folder: Path | None = None) -> list[tuple[Path, str]]:
    """Where a data path is looked for, in order, each with the name of the place.

    Parameters
    ----------
    text
        The path as given. An absolute path is its only candidate.
    case_folder
        The folder of the case file that names the path (None: no case file,
        as for ``crashrecon pulse``).
    """
    p = Path(text).expanduser()
    if p.is_absolute():
        return [(p, "as given")]
    places: list[tuple[Path, str]] = []
    if case_folder is not None:
        places.append((case_folder, "beside the case file"))
    places.append((Path.cwd(), "working directory"))
    places += [
        (Path(d), f"${DATA_ENV}") for d in os.environ.get(DATA_ENV, "").split(os.pathsep) if d
    ]
    places.append((SHIPPED_DATA, "shipped data"))
    return [(folder / p, where) for folder, where in places]


def not_found_message(text: str | Path, candidates: list[tuple[Path, str]]) -> str:
    """The message for a data path found nowhere: every place looked in."""
    tried = "; ".join(f"{shorten(str(path), 240)} ({where})" for path, where in candidates)
    unset = "" if os.environ.get(DATA_ENV) else f" (${DATA_ENV} is not set)"
    return (
        f"data {excerpt(str(text))} not found; looked in: {tried}{unset}. Give an absolute path "
        f"or set {DATA_ENV} to the folder that holds it"
    )


def resolve_data(text: str | Path, case_folder: Path | None = None) -> Path:
    """The first existing candidate of :func:`data_candidates`, resolved.

    Raises
    ------
    DataFileError
        The path exists nowhere; the message lists every place looked in.
    """
    candidates = data_candidates(text, case_folder)
    for path, _ in candidates:
        if path_exists(path):
            return path.resolve()
    raise DataFileError(not_found_message(text, candidates))

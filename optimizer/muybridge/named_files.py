"""Arguments that name a data file either by path or by its name in a data folder
(`--terrain step`, `muybridge optimise demo`)."""

from __future__ import annotations

from pathlib import Path


def find_named(name_or_path: str | Path, folder: Path, suffix: str) -> Path | None:
    """An existing path as given, else `folder/NAME+suffix` or `folder/NAME`; None if none."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    for cand in (folder / f"{name_or_path}{suffix}", folder / str(name_or_path)):
        if cand.is_file():
            return cand
    return None


def names_in(folder: Path, suffix: str) -> str:
    """The names `find_named` knows in `folder`, for an error's hint."""
    return ", ".join(sorted(f.stem for f in folder.glob(f"*{suffix}")))

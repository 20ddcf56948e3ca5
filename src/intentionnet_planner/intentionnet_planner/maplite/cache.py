"""Derived data cached beside a site manifest, keyed by the hashes of the files it came from."""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

CACHE_DIR = '.cache'
CACHE_FORMAT = 4  # bump when what is cached, or how it is computed, changes
T = TypeVar('T')


def file_digest(paths: Iterable[Path], *extra: object) -> str:
    """sha256 over file contents and extra values (parameters the derived data depends on)."""
    digest = hashlib.sha256(f'format {CACHE_FORMAT}'.encode())
    for path in paths:
        digest.update(Path(path).read_bytes())
    for value in extra:
        digest.update(repr(value).encode())
    return digest.hexdigest()[:20]


def cached(root: Path, kind: str, key: str, build: Callable[[], T], enabled: bool = True) -> T:
    """Return the cached value for (kind, key) or build, store (atomically) and return it."""
    if not enabled:
        return build()
    folder = root / CACHE_DIR
    path = folder / f'{kind}-{key}.pkl'
    try:
        with path.open('rb') as handle:
            return pickle.load(handle)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
        pass
    value = build()
    _store(folder, kind, path, value)
    return value


def _store(folder: Path, kind: str, path: Path, value: Any) -> None:
    """Write a cache file atomically and drop older entries of the same kind; a read-only bundle just skips it."""
    try:
        folder.mkdir(exist_ok=True)
        with tempfile.NamedTemporaryFile('wb', dir=folder, prefix='.tmp-', delete=False) as handle:
            pickle.dump(value, handle, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(handle.name, path)
        for stale in folder.glob(f'{kind}-*.pkl'):
            if stale != path:
                stale.unlink(missing_ok=True)
    except OSError:
        return

"""Fetch ToolWeb and ToolArtec at their pinned upstream commits, verified file by file.

Each dataset has a manifest in ``ptool/manifests/<name>.tsv`` (path, git blob sha1, size)
listing every upstream file at the pinned commit. Files come from a local mirror folder
(gzip copies, as in ``../shared/datasets``) when one is configured, else from
raw.githubusercontent.com. Every file's git blob sha1 is checked against the manifest (and
its sha256 against the mirror's SHA256SUMS where listed) before it is written; a file that
fails is refused, never used. Files the source does not have are recorded as missing.
"""
import fnmatch
import gzip
import hashlib
import os
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ptool.errors import PtoolError
from ptool.io import atomic_write
from ptool.progress import progress

MANIFEST_DIR = Path(__file__).parent / "manifests"
MIRROR_ENV = "PTOOL_DATASETS_MIRROR"


@dataclass(frozen=True)
class Dataset:
    """One upstream dataset: its folder name, GitHub repository and pinned commit."""

    name: str
    repo: str
    commit: str

    def url(self, path: str) -> str:
        return f"https://raw.githubusercontent.com/{self.repo}/{self.commit}/{path}"


def read_manifest(name: str) -> pd.DataFrame:
    """The pinned upstream file list of dataset ``name``: path, git_blob_sha1, size_bytes."""
    path = MANIFEST_DIR / f"{name}.tsv"
    if not path.is_file():
        raise PtoolError(f"no manifest for dataset '{name}' (expected {path})")
    return pd.read_csv(path, sep="\t", dtype=str)


def git_blob_sha1(data: bytes) -> str:
    """The sha1 git gives a file's content: sha1 of ``b"blob <size>\\0" + data``."""
    return hashlib.sha1(b"blob %d\0" % len(data) + data).hexdigest()


def resolve_mirror(configured: str | None, root: Path) -> Path | None:
    """The mirror folder to use: $PTOOL_DATASETS_MIRROR, else ``configured`` (relative to
    ``root``) when that folder exists, else None (download from upstream)."""
    env = os.environ.get(MIRROR_ENV)
    if env:
        folder = Path(env)
        if not folder.is_dir():
            raise PtoolError(f"{MIRROR_ENV}={env}: not a folder; unset it to download from upstream")
        return folder.resolve()
    if configured:
        folder = (root / configured).resolve()
        if folder.is_dir():
            return folder
    return None


def _read_sha256sums(folder: Path) -> dict[str, str]:
    sums = folder / "SHA256SUMS"
    if not sums.is_file():
        return {}
    pairs = (line.split(maxsplit=1) for line in sums.read_text().splitlines() if line.strip())
    return {name.strip().lstrip("*"): digest for digest, name in pairs}


def _from_mirror(folder: Path, path: str) -> bytes | None:
    for candidate, opener in ((folder / f"{path}.gz", gzip.open), (folder / path, open)):
        if candidate.is_file():
            try:
                with opener(candidate, "rb") as fh:
                    return fh.read()
            except (OSError, EOFError) as exc:
                raise PtoolError(f"{candidate}: unreadable mirror file ({exc}); refusing it") from exc
    return None


def _from_upstream(dataset: Dataset, path: str, timeout_s: float) -> bytes | None:
    try:
        with urllib.request.urlopen(dataset.url(path), timeout=timeout_s) as response:
            return response.read()
    except urllib.error.HTTPError as exc:
        if exc.code == 404:
            return None
        raise PtoolError(f"{dataset.url(path)}: HTTP {exc.code}") from exc
    except (urllib.error.URLError, TimeoutError) as exc:
        raise PtoolError(f"cannot download {dataset.url(path)} ({exc}); configure a mirror "
                         f"with {MIRROR_ENV}=/path/to/datasets") from exc


def select_files(manifest: pd.DataFrame, clouds: list[str]) -> pd.DataFrame:
    """Keep every non-cloud file and the ``.ply`` clouds matching any glob in ``clouds``."""
    is_cloud = manifest["path"].str.endswith(".ply")
    wanted = manifest["path"].map(lambda p: any(fnmatch.fnmatch(p, g) for g in clouds))
    return manifest[~is_cloud | wanted]


def fetch_dataset(dataset: Dataset, out_dir: Path, mirror: Path | None,
                  clouds: list[str] = ("*",), manifest: pd.DataFrame | None = None,
                  timeout_s: float = 60.0) -> pd.DataFrame:
    """Fetch, verify and write the manifest files of ``dataset`` under ``out_dir/<name>/``.

    ``clouds`` are glob patterns choosing which ``.ply`` clouds to fetch (all other files
    always come); ``manifest`` defaults to the pinned one in ``ptool/manifests``.
    Returns one row per upstream file: dataset, path, status ("ok" or "missing"), source,
    size_bytes, git_blob_sha1. Raises `PtoolError` naming every file whose content does not
    match its pinned hash (nothing unverified is left on disk).
    """
    manifest = select_files(read_manifest(dataset.name) if manifest is None else manifest,
                            list(clouds))
    target = out_dir / dataset.name
    target.mkdir(parents=True, exist_ok=True)
    source_dir = mirror / dataset.name if mirror else None
    sha256 = _read_sha256sums(source_dir) if source_dir else {}
    rows, refused = [], []
    for entry in progress(manifest.itertuples(), total=len(manifest), desc=dataset.name):
        data = (_from_mirror(source_dir, entry.path) if source_dir
                else _from_upstream(dataset, entry.path, timeout_s))
        row = {"dataset": dataset.name, "path": entry.path, "git_blob_sha1": entry.git_blob_sha1}
        if data is None:
            rows.append(row | {"status": "missing", "source": "", "size_bytes": pd.NA})
            continue
        problem = _check(data, entry, sha256.get(entry.path))
        if problem:
            refused.append(f"{dataset.name}/{entry.path}: {problem}")
            continue
        with atomic_write(target / entry.path) as tmp:
            tmp.write_bytes(data)
        rows.append(row | {"status": "ok", "source": "mirror" if source_dir else "upstream",
                           "size_bytes": len(data)})
    if refused:
        raise PtoolError("refusing files that do not match their pinned hashes (corrupted or "
                         "tampered; re-fetch them):\n  " + "\n  ".join(refused))
    return pd.DataFrame(rows, columns=["dataset", "path", "status", "source", "size_bytes",
                                       "git_blob_sha1"])


def _check(data: bytes, entry, sha256: str | None) -> str | None:
    """Why ``data`` does not match its manifest entry, or None when it does."""
    if entry.size_bytes not in ("unknown", None) and str(len(data)) != entry.size_bytes:
        return f"size {len(data)} bytes, expected {entry.size_bytes}"
    if git_blob_sha1(data) != entry.git_blob_sha1:
        return f"git blob sha1 {git_blob_sha1(data)}, expected {entry.git_blob_sha1}"
    if sha256 and hashlib.sha256(data).hexdigest() != sha256:
        return "sha256 differs from the mirror's SHA256SUMS"
    return None


def fetch_all(datasets: list[Dataset], out_dir: Path, mirror: Path | None,
              clouds: list[str] = ("*",)) -> pd.DataFrame:
    """Fetch every dataset; write and return the combined ``out_dir/manifest.csv``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    table = pd.concat([fetch_dataset(d, out_dir, mirror, clouds) for d in datasets],
                      ignore_index=True)
    write_manifest(table, out_dir / "manifest.csv")
    return table


def write_manifest(table: pd.DataFrame, path: Path) -> None:
    """Write the fetched files' table as CSV without its ``source`` column, so the folder's
    hash (data/raw in dvc.lock) is the same whether the files came from the mirror or upstream."""
    with atomic_write(path) as tmp:
        table.drop(columns="source").to_csv(tmp, index=False)

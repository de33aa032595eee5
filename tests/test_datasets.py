"""The datasets stage against small fake mirrors the tests build: verified or refused."""
import gzip
import hashlib

import pandas as pd
import pytest

from ptool import PtoolError
from ptool.data.datasets import (Dataset, fetch_dataset, git_blob_sha1, read_manifest,
                                 resolve_mirror, write_manifest)

DATASET = Dataset("fakeweb", "someone/FakeWeb", "0" * 40)
FILES = {"a_3dwh.ply": b"ply\nformat ascii 1.0\nend_header\n", "labels.csv": b"a,0.1,2\n",
         "b_3dwh.ply": b"ply\nbinary\n"}


def build_mirror(root, files=FILES, missing=("b_3dwh.ply",)):
    """A mirror folder holding gzip copies of ``files`` (minus ``missing``), and the manifest."""
    folder = root / "mirror" / DATASET.name
    folder.mkdir(parents=True)
    sums = []
    for name, data in files.items():
        if name in missing:
            continue
        with gzip.open(folder / f"{name}.gz", "wb") as fh:
            fh.write(data)
        sums.append(f"{hashlib.sha256(data).hexdigest()}  {name}")
    (folder / "SHA256SUMS").write_text("\n".join(sums) + "\n")
    manifest = pd.DataFrame({"path": list(files),
                             "git_blob_sha1": [git_blob_sha1(d) for d in files.values()],
                             "size_bytes": [str(len(d)) for d in files.values()]})
    return root / "mirror", manifest


def test_git_blob_sha1_matches_git():
    # `printf 'hello\n' | git hash-object --stdin`
    assert git_blob_sha1(b"hello\n") == "ce013625030ba8dba906f756967f9e9ca394464a"


def test_fake_mirror_is_fetched_verified_and_missing_files_recorded(tmp_path):
    mirror, manifest = build_mirror(tmp_path)
    table = fetch_dataset(DATASET, tmp_path / "raw", mirror, manifest=manifest)
    assert dict(zip(table.path, table.status)) == {"a_3dwh.ply": "ok", "labels.csv": "ok",
                                                   "b_3dwh.ply": "missing"}
    assert (tmp_path / "raw" / "fakeweb" / "a_3dwh.ply").read_bytes() == FILES["a_3dwh.ply"]
    assert not (tmp_path / "raw" / "fakeweb" / "b_3dwh.ply").exists()


def test_cloud_globs_select_clouds_but_keep_other_files(tmp_path):
    mirror, manifest = build_mirror(tmp_path, missing=())
    table = fetch_dataset(DATASET, tmp_path / "raw", mirror, clouds=["b_*"], manifest=manifest)
    assert sorted(table.path) == ["b_3dwh.ply", "labels.csv"]


def test_tampered_file_is_refused_and_never_written(tmp_path):
    mirror, manifest = build_mirror(tmp_path)
    with gzip.open(mirror / DATASET.name / "labels.csv.gz", "wb") as fh:
        fh.write(b"a,0.1,4\n")  # same size, different rating
    with pytest.raises(PtoolError, match="fakeweb/labels.csv: git blob sha1"):
        fetch_dataset(DATASET, tmp_path / "raw", mirror, manifest=manifest)
    assert not (tmp_path / "raw" / "fakeweb" / "labels.csv").exists()


def test_corrupt_gzip_is_refused(tmp_path):
    mirror, manifest = build_mirror(tmp_path)
    path = mirror / DATASET.name / "labels.csv.gz"
    path.write_bytes(path.read_bytes()[:10])
    with pytest.raises(PtoolError, match="labels.csv.gz: unreadable mirror file"):
        fetch_dataset(DATASET, tmp_path / "raw", mirror, manifest=manifest)


def test_tampered_real_mirror_file_is_refused(tmp_path, mirror):
    """A copy of one real ToolArtec label file, changed by one byte, fails its pinned hash."""
    manifest = read_manifest("toolartec")
    manifest = manifest[manifest.path == "groundtruth_hammering_nail.csv"]
    folder = tmp_path / "mirror" / "toolartec"
    folder.mkdir(parents=True)
    data = (mirror / "toolartec" / "groundtruth_hammering_nail.csv").read_bytes()
    good = Dataset("toolartec", "pauloabelha/ToolArtec", "x")
    (folder / "groundtruth_hammering_nail.csv").write_bytes(data)
    table = fetch_dataset(good, tmp_path / "ok", tmp_path / "mirror", manifest=manifest)
    assert list(table.status) == ["ok"]
    (folder / "groundtruth_hammering_nail.csv").write_bytes(data.replace(b",4\n", b",3\n", 1))
    with pytest.raises(PtoolError, match="groundtruth_hammering_nail.csv"):
        fetch_dataset(good, tmp_path / "bad", tmp_path / "mirror", manifest=manifest)


def test_mirror_resolution_order(tmp_path, monkeypatch):
    (tmp_path / "m").mkdir()
    monkeypatch.delenv("PTOOL_DATASETS_MIRROR", raising=False)
    assert resolve_mirror("m", tmp_path) == (tmp_path / "m").resolve()
    assert resolve_mirror("absent", tmp_path) is None
    monkeypatch.setenv("PTOOL_DATASETS_MIRROR", str(tmp_path / "nope"))
    with pytest.raises(PtoolError, match="not a folder"):
        resolve_mirror("m", tmp_path)


def test_pinned_manifests_list_every_upstream_file():
    assert len(read_manifest("toolweb").query("path.str.endswith('.ply')")) == 116
    assert len(read_manifest("toolartec").query("path.str.endswith('.ply')")) == 50


class LocalDataset(Dataset):
    """A dataset whose 'upstream' is an HTTP server on localhost."""

    base = ""

    def url(self, path):
        return f"{self.base}/{path}"


def test_download_from_upstream_verifies_and_records_404s(tmp_path):
    import functools
    import http.server
    import threading

    served = tmp_path / "upstream"
    served.mkdir()
    for name in ("a_3dwh.ply", "labels.csv"):  # b_3dwh.ply is absent upstream: a 404
        (served / name).write_bytes(FILES[name])
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(served))
    handler.log_message = lambda *a: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        dataset = LocalDataset(DATASET.name, DATASET.repo, DATASET.commit)
        object.__setattr__(dataset, "base", f"http://127.0.0.1:{server.server_port}")
        _, manifest = build_mirror(tmp_path)
        table = fetch_dataset(dataset, tmp_path / "raw", None, manifest=manifest)
        assert dict(zip(table.path, table.status)) == {"a_3dwh.ply": "ok", "labels.csv": "ok",
                                                       "b_3dwh.ply": "missing"}
        assert set(table.source[table.status == "ok"]) == {"upstream"}
        mirror, _ = build_mirror(tmp_path / "m")
        mirrored = fetch_dataset(DATASET, tmp_path / "raw_m", mirror, manifest=manifest)
        assert set(mirrored.source[mirrored.status == "ok"]) == {"mirror"}
        write_manifest(table, tmp_path / "upstream.csv")
        write_manifest(mirrored, tmp_path / "mirror.csv")
        assert (tmp_path / "upstream.csv").read_bytes() == (tmp_path / "mirror.csv").read_bytes()
        (served / "labels.csv").write_bytes(b"tampered\n")
        with pytest.raises(PtoolError, match="labels.csv: size"):
            fetch_dataset(dataset, tmp_path / "raw2", None, manifest=manifest)
    finally:
        server.shutdown()

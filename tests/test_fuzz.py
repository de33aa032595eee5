"""Property-based fuzzing of `load_cloud`, ``ptool assess`` and ``ptool ingest``.

Inputs are real files of every readable format (small ones, so a case takes milliseconds to
a second) mutated by byte flips, truncations, insertions and header edits, and generated
clouds and meshes with degenerate geometry (planar, collinear, duplicated, a few points, huge
and tiny scales, NaN and inf) or properties of the wrong type. Every case must either work or
end with exit status 2 and one ``ptool: error:`` line on stderr: no traceback, nothing from
Open3D on the terminal, no output file (whole or partial) left behind by a failure.

Hypothesis is derandomized, so every run tries the same cases. ``PTOOL_FUZZ_SCALE`` multiplies
the number of cases (``python -m bench fuzz`` runs more); ``PTOOL_FUZZ_COUNTS`` names a JSON
file that receives the number of cases tried per target.
"""
import ctypes
import functools
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings, strategies as st
from plyfile import PlyData, PlyElement

from ptool.cli import main
from ptool.errors import PtoolError
from ptool.io import Cloud, load_cloud, save_ply
from ptool.tasks import TASKS
from model_tools import small_models

SCALE = float(os.environ.get("PTOOL_FUZZ_SCALE", "1"))
EXAMPLES = {"load": 600, "assess": 80, "ingest": 50}
TRIED = {name: 0 for name in EXAMPLES}
LIBC = ctypes.CDLL(None)


def fuzz_settings(target: str):
    return settings(max_examples=int(EXAMPLES[target] * SCALE), deadline=None, derandomize=True,
                    database=None, print_blob=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.fixture(scope="module", autouse=True)
def record_counts():
    yield
    path = os.environ.get("PTOOL_FUZZ_COUNTS")
    if path:
        old = json.loads(Path(path).read_text()) if Path(path).is_file() else {}
        Path(path).write_text(json.dumps(old | {k: v for k, v in TRIED.items() if v}))


# ----------------------------------------------------------------------------- seed files

def tool_points(n: int, seed: int = 0) -> np.ndarray:
    """(n, 3) points of a small spatula: a round handle and a flat blade, metres."""
    rng = np.random.default_rng(seed)
    handle = n // 2
    t, z = rng.uniform(0, 2 * np.pi, handle), rng.uniform(-0.12, 0.0, handle)
    blade = np.column_stack([rng.uniform(-0.03, 0.03, n - handle), rng.uniform(-0.002, 0.002, n - handle),
                             rng.uniform(0.0, 0.08, n - handle)])
    return np.vstack([np.column_stack([0.01 * np.cos(t), 0.01 * np.sin(t), z]), blade])


def tool_mesh():
    import open3d as o3d

    mesh = o3d.geometry.TriangleMesh.create_cylinder(0.01, 0.25, resolution=8, split=2)
    mesh.compute_vertex_normals()
    return mesh


def write_ply_toolweb(path: Path, points: np.ndarray, faces: np.ndarray | None, text: bool):
    """ToolWeb's layout: float xyz, int segm, uchar rgb, faces as uchar-int lists."""
    vertex = np.empty(len(points), [("x", "f4"), ("y", "f4"), ("z", "f4"), ("segm", "i4"),
                                    ("red", "u1"), ("green", "u1"), ("blue", "u1")])
    for i, c in enumerate("xyz"):
        vertex[c] = points[:, i]
    vertex["segm"] = (points[:, 2] > 0).astype(np.int32) + 1
    vertex["red"] = 64
    elements = [PlyElement.describe(vertex, "vertex")]
    if faces is not None:
        face = np.empty(len(faces), [("vertex_indices", "i4", (3,))])
        face["vertex_indices"] = faces
        elements.append(PlyElement.describe(face, "face", len_types={"vertex_indices": "u1"}))
    PlyData(elements, text=text).write(str(path))


def write_ascii_stl(path: Path, vertices: np.ndarray, triangles: np.ndarray) -> None:
    facets = "".join("facet normal 0 0 1\n outer loop\n" + "".join(
        f"  vertex {x:.6g} {y:.6g} {z:.6g}\n" for x, y, z in vertices[t]) + " endloop\nendfacet\n"
        for t in triangles)
    path.write_text(f"solid tool\n{facets}endsolid tool\n")


@functools.cache
def seed_files() -> dict[str, bytes]:
    """Name (with extension) -> bytes of a small valid file, one per format and flavour."""
    import open3d as o3d

    folder = Path(tempfile.mkdtemp(prefix="ptool-fuzz-seeds-"))
    points = tool_points(24)
    mesh = tool_mesh()
    vertices, triangles = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
    write_ply_toolweb(folder / "toolweb.ply", points, None, text=True)
    write_ply_toolweb(folder / "toolweb_mesh.ply", vertices, triangles, text=True)
    normals = points / np.linalg.norm(points, axis=1, keepdims=True)
    save_ply(Cloud(points, normals, None, (points[:, 2] > 0).astype(np.int64)), folder / "binary.ply")
    np.savetxt(folder / "cloud.xyz", points)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    o3d.io.write_point_cloud(str(folder / "ascii.pcd"), pcd, write_ascii=True)
    o3d.io.write_point_cloud(str(folder / "binary.pcd"), pcd, write_ascii=False)
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        for name in ("mesh.obj", "mesh.off", "binary.stl"):
            o3d.io.write_triangle_mesh(str(folder / name), mesh)
    write_ascii_stl(folder / "ascii.stl", vertices, triangles)
    files = {p.name: p.read_bytes() for p in folder.iterdir()}
    shutil.rmtree(folder)
    return files


CLOUD_SEEDS = ("toolweb.ply", "binary.ply", "cloud.xyz", "ascii.pcd", "binary.pcd")
MESH_SEEDS = ("toolweb_mesh.ply", "mesh.obj", "mesh.off", "binary.stl", "ascii.stl")
HEADER_EDITS = [(b"float", b"double"), (b"float", b"uchar"), (b"float", b"int"), (b"int", b"float"),
                (b"int segm", b"float segm"), (b"int segm", b"list uchar int segm"),
                (b"uchar int", b"int int"), (b"ascii", b"binary_little_endian"),
                (b"binary_little_endian", b"ascii"), (b"binary_little_endian", b"binary_big_endian"),
                (b"element vertex", b"element vertices"), (b"end_header", b"end_headr"),
                (b"property", b"propertie"), (b"DATA ascii", b"DATA binary"),
                (b"DATA binary", b"DATA ascii"), (b"POINTS", b"POINTS 9"), (b"SIZE 8", b"SIZE 4"),
                (b"TYPE F", b"TYPE U"), (b"COUNT 1", b"COUNT 3"), (b"OFF", b"COFF"), (b"v ", b"vt "),
                (b"f ", b"l "), (b"solid", b"SOLID"), (b"facet normal", b"facet"), (b"\n", b"\r\n"),
                (b" ", b"\t"), (b"0.", b"nan"), (b"0.", b"inf"), (b"1", b"-")]


@st.composite
def mutated(draw, names=None):
    """(name, bytes): a seed file with one to three random mutations."""
    seeds = seed_files()
    name = draw(st.sampled_from(sorted(names or seeds)))
    data = bytearray(seeds[name])
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["flip", "digit", "truncate", "insert", "delete", "header",
                                     "count"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[at] ^= draw(st.integers(1, 255))
        elif kind == "digit" and data:  # a plausible typo in a text file
            data[at] = draw(st.sampled_from(b"0123456789-. \n"))
        elif kind == "truncate":
            del data[draw(st.one_of(st.integers(0, 64), st.just(at))):]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=16))
        elif kind == "delete":
            del data[at:at + draw(st.integers(1, 64))]
        elif kind == "header":
            old, new = draw(st.sampled_from(HEADER_EDITS))
            data = bytearray(bytes(data).replace(old, new, draw(st.sampled_from([1, -1]))))
        elif kind == "count":  # change a number in the header (vertex / face / point counts)
            text = bytes(data[:400])
            digits = [i for i in range(len(text)) if chr(text[i]).isdigit()]
            if digits:
                i = draw(st.sampled_from(digits))
                data[i:i + 1] = str(draw(st.sampled_from([0, 1, 2, 9, 99999]))).encode()
    return name, bytes(data)


# ----------------------------------------------------------------------------- generated geometry

SHAPES = ("tool", "planar", "collinear", "duplicated", "few", "one_point_repeated", "sphere")


@st.composite
def geometry(draw):
    """(n, 3) float64 points of a degenerate or awkward cloud, possibly scaled and with NaN/inf."""
    shape = draw(st.sampled_from(SHAPES))
    n = draw(st.integers(1, 9)) if shape == "few" else draw(st.integers(10, 30))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    if shape == "tool":
        points = tool_points(n, int(rng.integers(1000)))
    elif shape == "planar":
        points = np.column_stack([rng.uniform(-0.1, 0.1, (n, 2)), np.zeros(n)])
        points[:, 2] += draw(st.sampled_from([0.0, 1e-7, 1e-4])) * rng.standard_normal(n)
    elif shape == "collinear":
        points = np.outer(rng.uniform(-0.1, 0.1, n), rng.standard_normal(3))
    elif shape == "duplicated":
        points = np.repeat(tool_points(max(n // 4, 2)), 4, axis=0)[:n]
    elif shape == "one_point_repeated":
        points = np.tile(rng.standard_normal(3), (n, 1))
    elif shape == "sphere":
        v = rng.standard_normal((n, 3))
        points = 0.05 * v / np.linalg.norm(v, axis=1, keepdims=True)
    else:
        points = rng.uniform(-0.1, 0.1, (n, 3))
    points = points * draw(st.sampled_from([1.0, 1e-9, 1e-5, 1e-3, 100.0, 1000.0, 1e6, 1e12]))
    points = points + draw(st.sampled_from([0.0, 1e3, 1e7]))
    bad = draw(st.sampled_from([None, np.nan, np.inf, -np.inf]))
    if bad is not None:
        points[draw(st.integers(0, len(points) - 1))] = bad
    return shape, points


def write_generated(folder: Path, fmt: str, points: np.ndarray, variant: str) -> Path:
    """Write ``points`` as ``fmt``; ``variant`` picks a property of the wrong type for PLY."""
    path = folder / f"gen.{fmt}"
    n = len(points)
    if fmt == "xyz":
        np.savetxt(path, points)
    elif fmt == "obj":  # a fan of triangles over the points
        faces = "".join(f"f 1 {i + 2} {i + 3}\n" for i in range(n - 2))
        path.write_text("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in points.tolist()) + faces)
    else:
        dtype = {"plain": "f8", "f4": "f4", "i4": "i4", "u1": "u1"}.get(variant, "f8")
        fields = [(c, dtype) for c in "xyz"]
        segm = {"segm_float": ("segm", "f4"), "segm_uchar": ("segm", "u1"), "segm_int": ("segm", "i4"),
                "segm_neg": ("segm", "i4")}.get(variant)
        normals = variant in ("normals_int", "normals")
        if normals:
            fields += [(c, "i2" if variant == "normals_int" else "f4") for c in ("nx", "ny", "nz")]
        if segm:
            fields.append(segm)
        vertex = np.zeros(n, fields)
        with np.errstate(all="ignore"):
            for i, c in enumerate("xyz"):
                vertex[c] = points[:, i]
            if normals:
                vertex["nz"] = 1
            if segm:
                vertex["segm"] = {"segm_float": np.linspace(-3, 1e9, n) + 0.5,
                                  "segm_neg": -np.arange(n) % 3}.get(variant, np.arange(n) % 2)
        PlyData([PlyElement.describe(vertex, "vertex")], text=variant == "text").write(str(path))
    return path


VARIANTS = ("plain", "text", "f4", "i4", "u1", "segm_float", "segm_uchar", "segm_int", "segm_neg",
            "normals", "normals_int")


# ----------------------------------------------------------------------------- the contract

class Terminal:
    """Everything written to file descriptors 1 and 2 (Python, C and C++ alike)."""

    def __init__(self, capfd):
        self.capfd = capfd

    def __enter__(self):
        LIBC.fflush(None)
        self.capfd.readouterr()
        return self

    def __exit__(self, *exc):
        LIBC.fflush(None)
        self.out, self.err = self.capfd.readouterr()


def check_run(argv: list[str], capfd, folder: Path, outputs: list[Path]) -> int:
    """Run the CLI in-process and check the contract; returns the exit status."""
    before = set(folder.iterdir())
    with Terminal(capfd) as term:
        code = main(argv)
    after = set(folder.iterdir())
    event(f"{argv[0]} {Path(argv[1]).name}: exit {code}")
    text = term.out + term.err
    assert "Traceback" not in text and "Open3D" not in text, text
    assert all(line.startswith("ptool: ") for line in term.err.splitlines()), term.err
    if code == 2:
        assert term.out == "", term.out
        assert term.err.count("\n") == 1 and term.err.startswith("ptool: error: "), term.err
        assert after == before, f"a failed run left {sorted(after - before)}"
    else:
        assert code == 0, (code, text)
        assert term.out.strip(), "a successful run printed nothing"
        assert not [p for p in after - before if p.name.startswith(".")], "temporary files left"
        for out in outputs:
            assert len(load_cloud(out)) > 0
    return code


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """A folder with a small, fast task model for every task."""
    return small_models(tmp_path_factory.mktemp("models"), 40)


@pytest.fixture
def workdir():
    """A fresh folder per test function; each example empties it."""
    folder = Path(tempfile.mkdtemp(prefix="ptool-fuzz-"))
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def write_case(folder: Path, case) -> Path:
    """Write one drawn input into ``folder``: (name, bytes) of a mutated file, or (geometry,
    format, variant) of a generated cloud; return its path."""
    if isinstance(case[0], str):
        path = folder / case[0]
        path.write_bytes(case[1])
        return path
    (_, points), fmt, variant = case
    return write_generated(folder, fmt, points, variant)


def fresh(folder: Path) -> Path:
    for p in folder.iterdir():
        shutil.rmtree(p) if p.is_dir() else p.unlink()
    return folder


# ----------------------------------------------------------------------------- targets

@fuzz_settings("load")
@given(case=st.one_of(mutated(), geometry().flatmap(
    lambda g: st.tuples(st.just(g), st.sampled_from(["ply", "xyz", "obj"]), st.sampled_from(VARIANTS)))))
def test_load_cloud(case, workdir, capfd):
    TRIED["load"] += 1
    folder = fresh(workdir)
    path = write_case(folder, case)
    with Terminal(capfd) as term:
        try:
            cloud = load_cloud(path)
        except PtoolError as exc:
            assert str(path) in str(exc)
            cloud = None
    event(f"{path.name}: {'read' if cloud is not None else 'refused'}")
    if not isinstance(case[0], str) and case[1:] == ("ply", "segm_float"):
        assert cloud is None, "segment ids that are not whole numbers were accepted"
    assert term.out == "" and term.err == "", term.out + term.err
    if cloud is not None:
        n = len(cloud)
        assert cloud.points.shape == (n, 3) and n > 0 and np.isfinite(cloud.points).all()
        assert cloud.normals is None or cloud.normals.shape == (n, 3)
        assert cloud.segments is None or (cloud.segments.shape == (n,)
                                          and cloud.segments.dtype == np.int64)
        assert cloud.faces is None or (cloud.faces.ndim == 2 and cloud.faces.shape[1] == 3)


@fuzz_settings("assess")
@given(case=st.one_of(mutated(CLOUD_SEEDS), geometry().flatmap(
    lambda g: st.tuples(st.just(g), st.sampled_from(["ply", "xyz"]), st.sampled_from(VARIANTS)))),
    task=st.sampled_from(TASKS + ("all",)), out=st.sampled_from([None, None, "out.ply", "out.ply", "input", "out.txt"]),
    mass=st.sampled_from(["0.3"] * 6 + ["0.05", "-1", "nan"]))
def test_assess(case, task, out, mass, models, workdir, capfd):
    TRIED["assess"] += 1
    folder = fresh(workdir)
    path = write_case(folder, case)
    argv = ["assess", str(path), "--task", task, "--mass", mass, "--models", str(models)]
    outputs = []
    if out is not None:
        target = path if out == "input" else folder / out
        argv += ["--out", str(target)]
        outputs = [target] if task != "all" else [
            target.with_name(f"{target.stem}_{t}{target.suffix}") for t in TASKS]
    original = path.read_bytes()
    code = check_run(argv, capfd, folder, outputs)
    assert path.read_bytes() == original, "the input was changed"
    if (out == "input" and task != "all") or out == "out.txt" or mass in ("-1", "nan"):
        assert code == 2


@fuzz_settings("ingest")
@given(case=st.one_of(mutated(MESH_SEEDS), geometry().map(lambda g: (g, "obj", "plain"))),
       category=st.sampled_from(["pen", "hammer", "frying pan", "pen", "unicorn"]),
       out=st.sampled_from([None, "ingested.ply", "ingested.ply", "input", "sub/dir/x.ply"]))
def test_ingest(case, category, out, workdir, capfd):
    TRIED["ingest"] += 1
    folder = fresh(workdir)
    path = write_case(folder, case)
    argv = ["ingest", str(path), "--category", category, "--points", "100",
            "--params", str(folder / "none.yaml")]
    target = path.with_name(path.stem + "_ingested.ply") if out is None else \
        path if out == "input" else folder / out
    if out is not None:
        argv += ["--out", str(target)]
    original = path.read_bytes()
    code = check_run(argv, capfd, folder, [target])
    assert path.read_bytes() == original, "the input was changed"
    if out == "input" or category == "unicorn":
        assert code == 2

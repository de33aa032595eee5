"""Read point clouds and meshes into one `Cloud` value.

PLY (ASCII and binary, with the datasets' ``segm`` vertex property) is read with plyfile, but
for the datasets' plain ASCII files (`_ascii_ply`: one numpy parse per element, the same numbers);
PCD and XYZ with Open3D's point-cloud reader; OBJ, STL and OFF with Open3D's mesh reader
(their vertices become the points and their triangles the faces; `sample_surface` turns a
mesh into an evenly sampled cloud when the vertices are too sparse).
"""
import os
import tempfile
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from plyfile import PlyData

from ptool.errors import PtoolError

POINT_FORMATS = (".pcd", ".xyz", ".xyzn", ".pts")
MESH_FORMATS = (".obj", ".stl", ".off")
FORMATS = (".ply",) + POINT_FORMATS + MESH_FORMATS


@dataclass(frozen=True, eq=False)
class Cloud:
    """A point cloud, optionally with normals, a triangle mesh and a segmentation.

    Attributes
    ----------
    points : (n, 3) float64, metres
    normals : (n, 3) float64 unit vectors, or None
    faces : (k, 3) int64 indices into ``points``, or None
    segments : (n,) int64 segment id per point, or None
    """

    points: np.ndarray
    normals: np.ndarray | None = None
    faces: np.ndarray | None = None
    segments: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.points)


def load_cloud(path: str | Path) -> Cloud:
    """Read a point cloud or mesh file into a `Cloud`.

    Raises `PtoolError` naming the file for a missing, empty, unreadable or truncated file,
    an unknown extension, or non-finite coordinates.
    """
    path = Path(path)
    if path.is_dir():
        raise PtoolError(f"{path}: is a folder; give the point cloud or mesh file inside it")
    if not path.is_file():
        raise PtoolError(f"{path}: file not found")
    if path.stat().st_size == 0:
        raise PtoolError(f"{path}: file is empty")
    suffix = path.suffix.lower()
    if suffix == ".ply":
        cloud = _read_ply(path)
    elif suffix in POINT_FORMATS:
        cloud = _read_o3d_points(path)
    elif suffix in MESH_FORMATS:
        cloud = _read_o3d_mesh(path)
    else:
        raise PtoolError(f"{path}: unknown extension '{suffix}'; readable: {', '.join(FORMATS)}")
    return validated(cloud, str(path))


def validated(cloud: Cloud, name: str) -> Cloud:
    """Check shapes and finiteness of a `Cloud`; ``name`` labels the error messages."""
    pts = np.asarray(cloud.points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise PtoolError(f"{name}: points must have shape (n, 3), got {pts.shape}")
    if len(pts) == 0:
        raise PtoolError(f"{name}: no points")
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        raise PtoolError(f"{name}: {bad.sum()} of {len(pts)} points have NaN or infinite "
                         "coordinates; clean the file or drop those points")
    n = len(pts)
    normals, segments = cloud.normals, cloud.segments
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        if normals.shape != (n, 3) or not np.isfinite(normals).all():
            raise PtoolError(f"{name}: normals must be {n} finite rows of 3 numbers; drop or "
                             "recompute them")
    if segments is not None:
        segments = np.asarray(segments)
        if segments.shape != (n,) or not np.issubdtype(segments.dtype, np.integer):
            raise PtoolError(f"{name}: segments must be {n} integer ids, got shape "
                             f"{segments.shape} of {segments.dtype}")
    if cloud.faces is not None and len(cloud.faces) and (cloud.faces.max() >= n or cloud.faces.min() < 0):
        raise PtoolError(f"{name}: faces index vertices outside 0..{n - 1}")
    return Cloud(pts, normals, cloud.faces, segments)


def _read_ply(path: Path) -> Cloud:
    try:
        vertex, faces = _ascii_ply(path) or _plyfile_ply(path)
        names = vertex.dtype.names
        points = np.column_stack([vertex[c] for c in "xyz"]).astype(np.float64)
        normals = None
        if {"nx", "ny", "nz"} <= set(names):
            normals = np.column_stack([vertex[c] for c in ("nx", "ny", "nz")]).astype(np.float64)
        segments = _segment_ids(vertex["segm"], path) if "segm" in names else None
    except PtoolError:
        raise
    except Exception as exc:  # plyfile raises many types for malformed or truncated files
        raise PtoolError(f"{path}: cannot read PLY ({exc}); the file may be truncated or corrupt") from exc
    return Cloud(points, normals, faces, segments)


def _plyfile_ply(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """(vertex table as a structured array, (k, 3) int64 triangles or None) read by plyfile."""
    with warnings.catch_warnings():  # plyfile's warnings on a bad file: our error says it
        warnings.simplefilter("ignore")
        ply = PlyData.read(str(path))
    faces = None
    if "face" in ply and ply["face"].count:
        prop = ply["face"].data.dtype.names[0]
        faces = _triangulate(ply["face"][prop])
    return ply["vertex"].data, faces


_PLY_SCALARS = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
                "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
                "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
                "float64": "f8"}


def _ascii_ply_header(header: str) -> list | None:
    """[(element, count, [(property, dtype) or (property, "list")])] of an ASCII PLY header
    (the text before ``end_header``), or None when it is not one."""
    lines = [line.split() for line in header.split("\n")]
    lines = [w for w in lines if w and w[0] not in ("comment", "obj_info")]
    if not lines or lines[0] != ["ply"] or lines[1:2] != [["format", "ascii", "1.0"]]:
        return None
    elements = []
    for words in lines[2:]:
        if words[0] == "element" and len(words) == 3 and words[2].isdigit():
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements and len(words) == 3 and words[1] in _PLY_SCALARS:
            elements[-1][2].append((words[2], _PLY_SCALARS[words[1]]))
        elif (words[0] == "property" and elements and words[1:4] == ["list", "uchar", "int"]
              and len(words) == 5):
            elements[-1][2].append((words[4], "list"))
        else:
            return None
    return elements


def _ascii_ply(path: Path) -> tuple[np.ndarray, np.ndarray | None] | None:
    """What `_plyfile_ply` returns, for an ASCII PLY file whose only elements are the vertices
    (scalar properties) and, after them, triangles (one ``list uchar int`` property); None for
    any other file, malformed ones included (plyfile reads them, or says what is wrong).

    Each element's block is parsed by one `numpy.loadtxt`, fields as their declared types,
    where plyfile parses line by line: the same arrays (tested on every dataset cloud),
    several times faster."""
    data = path.read_bytes()
    end = data.find(b"end_header")
    if end < 0:
        return None
    try:
        elements = _ascii_ply_header(data[:end].decode("ascii"))
        lines = data[data.index(b"\n", end) + 1:].decode("ascii").split("\n")
    except (UnicodeDecodeError, ValueError):
        return None
    if not elements or elements[0][0] != "vertex" or len(elements) > 2:
        return None
    (_, n, props), faces = elements[0], None
    if n == 0 or any(kind == "list" for _, kind in props) or len(lines) < n:
        return None
    try:
        vertex = np.loadtxt(lines[:n], dtype=np.dtype(props), comments=None, ndmin=1)
        if len(elements) == 2:
            name, k, face_props = elements[1]
            if name != "face" or [kind for _, kind in face_props] != ["list"] or len(lines) < n + k:
                return None
            rows = np.loadtxt(lines[n:n + k], dtype=np.int64, comments=None, ndmin=2)
            if rows.shape != (k, 4) or (rows[:, 0] != 3).any() or \
                    (np.abs(rows[:, 1:]) >= 2**31).any():
                return None
            faces = rows[:, 1:].copy() if k else None
    except ValueError:  # a field that is not a number of its type, a short or long line
        return None
    return (vertex, faces) if len(vertex) == n else None


def _segment_ids(values: np.ndarray, path: Path) -> np.ndarray:
    """(n,) int64 segment ids from a ``segm`` property: integers, or floats holding whole numbers."""
    values = np.asarray(values)
    if np.issubdtype(values.dtype, np.integer):
        return values.astype(np.int64)
    whole = np.isfinite(values) & (np.abs(values) < 2**31) & (values == np.round(values))
    if not whole.all():
        raise PtoolError(f"{path}: vertex property 'segm' holds {(~whole).sum()} values that are "
                         f"not whole numbers (e.g. {float(values[~whole][0]):g}); segment ids must be "
                         "integers: fix the file or remove the property")
    return values.astype(np.int64)


def _triangulate(polygons) -> np.ndarray:
    """Fan-triangulate a sequence of vertex-index polygons into (k, 3) int64 triangles."""
    lengths = np.fromiter((len(p) for p in polygons), dtype=np.int64, count=len(polygons))
    if (lengths == 3).all():
        return np.vstack(polygons).astype(np.int64)
    tris = [(p[0], p[i], p[i + 1]) for p in polygons for i in range(1, len(p) - 1)]
    return np.asarray(tris, dtype=np.int64).reshape(-1, 3)


def _read_o3d_points(path: Path) -> Cloud:
    import open3d as o3d

    fmt = "xyz" if path.suffix.lower() in (".xyz", ".pts") else "auto"
    try:
        with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
            pcd = o3d.io.read_point_cloud(str(path), format=fmt)
    except (MemoryError, RuntimeError) as exc:  # e.g. a header announcing 10^15 points
        raise PtoolError(f"{path}: cannot read it ({type(exc).__name__}: {exc}); the file may "
                         "be corrupt") from exc
    if not pcd.has_points():
        raise PtoolError(f"{path}: no points could be read; check the file is a valid "
                         f"{path.suffix} point cloud")
    normals = np.asarray(pcd.normals, dtype=np.float64) if pcd.has_normals() else None
    return Cloud(np.asarray(pcd.points, dtype=np.float64), normals)


def _read_o3d_mesh(path: Path) -> Cloud:
    import open3d as o3d

    if path.suffix.lower() == ".off":  # Open3D's OFF reader crashes on some corrupt files
        vertices, faces = _parse_off(path)
        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices),
                                         o3d.utility.Vector3iVector(faces.astype(np.int32)))
    else:
        with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
            mesh = o3d.io.read_triangle_mesh(str(path))
    if not mesh.has_vertices():
        raise PtoolError(f"{path}: no mesh could be read (no vertices, or vertices without "
                         f"faces); check it is a valid {path.suffix} mesh, or save bare points "
                         "as .xyz or .ply")
    mesh.remove_duplicated_vertices()
    faces = np.asarray(mesh.triangles, dtype=np.int64) if mesh.has_triangles() else None
    return Cloud(np.asarray(mesh.vertices, dtype=np.float64), None, faces)


def _parse_off(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) float64 and fan-triangulated faces (k, 3) int64 of an ASCII OFF file
    (any header variant: OFF, COFF, NOFF, ...; extra per-vertex or per-face values ignored)."""
    def fail(problem):
        return PtoolError(f"{path}: cannot read OFF ({problem}); the file may be truncated or corrupt")

    try:
        text = path.read_text(encoding="ascii")
    except UnicodeDecodeError as exc:
        raise fail(f"non-ASCII byte at position {exc.start}") from exc
    lines = [line.split("#")[0].split() for line in text.splitlines()]
    lines = [words for words in lines if words]
    if lines and lines[0][0].isalpha():
        keyword = lines[0].pop(0)
        if not keyword.endswith("OFF"):
            raise fail(f"header keyword {keyword!r}")
        if not lines[0]:
            lines.pop(0)
    try:
        n_vertices, n_faces = int(lines[0][0]), int(lines[0][1])
        if n_vertices < 0 or n_faces < 0 or len(lines) < 1 + n_vertices + n_faces:
            raise fail(f"{len(lines) - 1} data lines for {n_vertices} vertices and {n_faces} faces")
        vertices = np.array([[float(v) for v in words[:3]] for words in lines[1:1 + n_vertices]])
        polygons = [[int(v) for v in words[1:1 + int(words[0])]]
                    for words in lines[1 + n_vertices:1 + n_vertices + n_faces]]
    except (IndexError, ValueError) as exc:
        raise fail(str(exc)) from exc
    if vertices.shape != (n_vertices, 3):
        raise fail("a vertex line has fewer than 3 coordinates")
    polygons = [p for p in polygons if len(p) >= 3]
    faces = _triangulate(polygons) if polygons else np.zeros((0, 3), dtype=np.int64)
    if len(faces) and (faces.min() < 0 or faces.max() >= n_vertices):
        raise fail(f"faces index vertices outside 0..{n_vertices - 1}")
    return vertices.reshape(-1, 3), faces


def sample_surface(cloud: Cloud, n: int, seed: int = 0) -> Cloud:
    """Sample ``n`` points uniformly by area over the cloud's triangles.

    Segment ids are carried over from each triangle's first vertex. Raises `PtoolError` when
    the cloud has no faces.
    """
    if cloud.faces is None or len(cloud.faces) == 0:
        raise PtoolError("cannot sample a surface: the mesh has no faces")
    tri = cloud.points[cloud.faces]                         # (k, 3, 3)
    if not triangle_areas(tri).sum() > 0:
        raise PtoolError("cannot sample a surface: every face has zero area")
    points, pick = sample_triangles(tri, n, np.random.default_rng(seed))
    segments = None if cloud.segments is None else cloud.segments[cloud.faces[pick, 0]]
    return Cloud(points, None, None, segments)


def triangle_areas(tri: np.ndarray) -> np.ndarray:
    """Areas (k,) of triangles (k, 3, 3)."""
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def sample_triangles(tri: np.ndarray, n: int, rng: np.random.Generator) -> tuple:
    """``n`` points uniformly by area over triangles (k, 3, 3) of positive total area.

    Returns the points (n, 3) and the triangle (n,) each point lies in.
    """
    area = triangle_areas(tri)
    pick = rng.choice(len(tri), size=n, p=area / area.sum())
    u, v = rng.random((2, n))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = tri[pick]
    return t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0]), pick


def save_ply(cloud: Cloud, path: str | Path, colors: np.ndarray | None = None) -> None:
    """Write a `Cloud` as binary PLY (with ``segm`` and optional (n, 3) uint8 ``colors``)."""
    from plyfile import PlyElement

    fields = [("x", "f8"), ("y", "f8"), ("z", "f8")]
    columns = list(cloud.points.T)
    if cloud.normals is not None:
        fields += [("nx", "f8"), ("ny", "f8"), ("nz", "f8")]
        columns += list(cloud.normals.T)
    if cloud.segments is not None:
        fields.append(("segm", "i4"))
        columns.append(cloud.segments)
    if colors is not None:
        fields += [("red", "u1"), ("green", "u1"), ("blue", "u1")]
        columns += list(np.asarray(colors, dtype=np.uint8).T)
    vertex = np.empty(len(cloud.points), dtype=fields)
    for (name, _), column in zip(fields, columns):
        vertex[name] = column
    elements = [PlyElement.describe(vertex, "vertex")]
    if cloud.faces is not None and len(cloud.faces):
        face = np.empty(len(cloud.faces), dtype=[("vertex_indices", "i4", (3,))])
        face["vertex_indices"] = cloud.faces
        elements.append(PlyElement.describe(face, "face"))
    with atomic_write(path) as tmp:
        PlyData(elements).write(str(tmp))


def quiet_open3d() -> None:
    """Silence Open3D's own warnings for the rest of the process (it prints them on stdout, so
    a command-line user would see them beside ours); its errors still raise."""
    import open3d as o3d

    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)


@contextmanager
def atomic_write(path: str | Path):
    """Yield a temporary path in ``path``'s folder; on success it replaces ``path`` in one
    rename (`os.replace`), so a reader or an interrupted write never sees a partial file. On
    failure the temporary file is removed and ``path`` is left as it was.

    Raises `PtoolError` when the folder does not exist or cannot be written.
    """
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}")
    except OSError as exc:
        raise PtoolError(f"{path}: cannot write there ({exc.strerror}); check the folder exists "
                         "and is writable") from exc
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except OSError as exc:  # disk full, permissions, a folder in the way
        raise PtoolError(f"{path}: cannot write it ({exc.strerror}); the old file, if any, is "
                         "unchanged") from exc
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (`atomic_write`)."""
    with atomic_write(path) as tmp:
        tmp.write_text(text)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output(out: str | Path, inputs, suffix: str = ".ply", new_folder: bool = False) -> Path:
    """``out`` as a Path, or `PtoolError` when it would overwrite one of ``inputs`` (paths),
    is a folder, does not end in ``suffix``, or lies in a missing folder (unless
    ``new_folder``: the caller creates it before writing)."""
    out = Path(out)
    if out.suffix.lower() != suffix:
        raise PtoolError(f"{out}: the output is written as {suffix[1:].upper()}; give a name "
                         f"ending in {suffix}")
    if out.is_dir():
        raise PtoolError(f"{out}: is a folder; give a file name ending in {suffix}")
    if not new_folder and not out.parent.is_dir():
        raise PtoolError(f"{out}: folder {out.parent} does not exist; create it first")
    for given in map(Path, inputs):
        if out.resolve() == given.resolve() or (out.exists() and given.exists()
                                                and out.samefile(given)):
            raise PtoolError(f"{out}: is the input file; writing there would replace it, so "
                             "give another --out")
    return out

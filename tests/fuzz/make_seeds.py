#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets (tests/fuzz) from the test
fixtures: the fixture scripts' files, the small real files of the shared data
folder where there is one, and a few files written here for the formats no
fixture script makes (NRRD, meshes, JSON settings).

Usage: make_seeds.py OUTDIR [SHARED_DATA]

OUTDIR/<target>/ holds the seeds of each target. Files over 64 KiB are left
out (a seed that large slows every mutation). A source of several files (an
OME-Zarr store, a folder of planes, a detached NRRD header) becomes one input
in the parts format of tests/fuzz/FuzzSupport.h: "name\\n" then the content,
parts separated by "\\n=====\\n".
"""
import gzip
import hashlib
import json
import os
import struct
import subprocess
import sys
import tempfile

import numpy as np
import tifffile

OUT = sys.argv[1]
SHARED = sys.argv[2] if len(sys.argv) > 2 else None
HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURES = os.path.join(HERE, "..", "fixtures")
LIMIT = 64 * 1024
SEPARATOR = b"\n=====\n"


def seed(target, content, name=None):
    folder = os.path.join(OUT, target)
    os.makedirs(folder, exist_ok=True)
    name = name or hashlib.sha1(content).hexdigest()[:16]
    with open(os.path.join(folder, name), "wb") as f:
        f.write(content)


def files_under(root):
    for base, _, names in os.walk(root):
        for n in sorted(names):
            yield os.path.join(base, n)


def small_files(root, suffixes):
    for path in files_under(root):
        if path.lower().endswith(suffixes) and os.path.getsize(path) <= LIMIT:
            yield path


def parts(root, limit=LIMIT):
    """A folder as one input of parts; None when it is too large."""
    out, total = [], 0
    for path in files_under(root):
        content = open(path, "rb").read()
        total += len(content)
        out.append(os.path.relpath(path, root).encode() + b"\n" + content)
    return SEPARATOR.join(out) if total <= limit else None


def run_fixture(script, out):
    os.makedirs(out, exist_ok=True)
    subprocess.run([sys.executable, os.path.join(FIXTURES, script), out], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


work = tempfile.mkdtemp(prefix="fluxel-seeds-")
made = {}
for name, script in [("tiff", "make_tiff_fixtures.py"), ("bad", "make_bad_tiffs.py"),
                     ("truncated", "make_truncated.py"), ("memory", "make_memory_fixtures.py"),
                     ("czi", "czi_make_fixtures.py"), ("lif", "lif_make.py"),
                     ("nd2", "nd2_decode.py"), ("zarr", "make_zarr_fixtures.py")]:
    out = os.path.join(work, name)
    try:
        run_fixture(script, out)
        made[name] = out
    except subprocess.CalledProcessError:
        print(f"make_seeds: {script} failed; its seeds are left out", file=sys.stderr)

# Images, one file each.
for key in ("tiff", "bad", "truncated", "memory"):
    for path in small_files(made.get(key, "/nonexistent"), (".tif", ".tiff", ".lsm")):
        seed("tiff", open(path, "rb").read())
for key, target, suffixes in [("czi", "czi", (".czi",)), ("lif", "lif", (".lif",)),
                              ("nd2", "nd2", (".nd2",)), ("truncated", "czi", (".czi",)),
                              ("truncated", "lif", (".lif",)), ("truncated", "nd2", (".nd2",))]:
    for path in small_files(made.get(key, "/nonexistent"), suffixes):
        seed(target, open(path, "rb").read())
if SHARED:
    for target, suffixes in [("tiff", (".tif", ".tiff", ".lsm")), ("czi", (".czi",)),
                             ("lif", (".lif",)), ("nd2", (".nd2",))]:
        for path in small_files(SHARED, suffixes):
            seed(target, open(path, "rb").read())
        # The real files are larger: their first 64 KiB, headers and all.
        for path in files_under(SHARED):
            if path.lower().endswith(suffixes) and os.path.getsize(path) > LIMIT:
                seed(target, open(path, "rb").read(LIMIT))

# OME-Zarr stores: each folder holding .zattrs/.zarray or zarr.json at its top.
def stores(root):
    for base, dirs, names in os.walk(root):
        if base.endswith((".zarr", ".ome.zarr")) or (
                base != root and ({".zattrs", ".zarray", "zarr.json"} & set(names))
                and not os.path.basename(os.path.dirname(base)).endswith(".zarr")):
            yield base
            dirs[:] = []

for root in [made.get("zarr")] + ([os.path.join(SHARED, "formats", "ome-zarr")] if SHARED else []):
    if root and os.path.isdir(root):
        for store in stores(root):
            content = parts(store)
            if content:
                seed("zarr", content)

# Planes: folders of single-page TIFFs.
rng = np.random.default_rng(7)
for count, dtype in [(3, np.uint8), (2, np.uint16)]:
    folder = os.path.join(work, f"planes-{count}")
    os.makedirs(folder)
    for z in range(count):
        tifffile.imwrite(os.path.join(folder, f"z{z:03d}.tif"),
                         rng.integers(0, 200, size=(6, 5)).astype(dtype))
    seed("planes", parts(folder))

# NRRD: attached and detached, the encodings users meet.
volume = rng.integers(0, 250, size=(3, 4, 5)).astype(np.uint8)
def nrrd_header(kind, encoding, extra=""):
    return (f"NRRD0004\ntype: {kind}\ndimension: 3\nsizes: 5 4 3\nspacings: 0.5 0.5 2\n"
            f"encoding: {encoding}\nendian: little\n{extra}").encode()
seed("nrrd", nrrd_header("uint8", "raw") + b"\n" + volume.tobytes())
seed("nrrd", nrrd_header("uint8", "gzip") + b"\n" + gzip.compress(volume.tobytes()))
seed("nrrd", nrrd_header("uint8", "ascii") + b"\n" +
     " ".join(str(v) for v in volume.ravel()).encode())
seed("nrrd", nrrd_header("uint16", "raw", "space units: \"microns\" \"microns\" \"microns\"\n") +
     b"\n" + volume.astype("<u2").tobytes())
four = rng.integers(0, 250, size=(2, 3, 4, 5)).astype(np.uint8)
seed("nrrd", b"NRRD0004\ntype: uint8\ndimension: 4\nsizes: 5 4 3 2\nkinds: space space space list\n"
     b"encoding: raw\n\n" + four.tobytes())
seed("nhdr", b"volume.nhdr\n" + nrrd_header("uint8", "raw", "data file: volume.raw\n") +
     SEPARATOR + b"volume.raw\n" + volume.tobytes())
seed("nhdr", b"volume.nhdr\n" + nrrd_header("uint8", "gzip", "data file: volume.raw.gz\n") +
     SEPARATOR + b"volume.raw.gz\n" + gzip.compress(volume.tobytes()))

# Meshes: a tetrahedron in each format, and the small real ones.
vertices = [(1, 1, 1), (10, 1, 1), (1, 9, 1), (1, 1, 5)]
faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
seed("mesh_obj", ("".join(f"v {x} {y} {z}\n" for x, y, z in vertices) +
                  "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)).encode())
seed("mesh_obj", ("o part\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in vertices) +
                  "vn 0 0 1\n" + "".join(f"f {a + 1}//1 {b + 1}//1 {c + 1}//1\n"
                                         for a, b, c in faces)).encode())
ply_head = ("ply\nformat {}\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n")
seed("mesh_ply", (ply_head.format("ascii 1.0") + "".join(f"{x} {y} {z}\n" for x, y, z in vertices)
                  + "".join(f"3 {a} {b} {c}\n" for a, b, c in faces)).encode())
seed("mesh_ply", ply_head.format("binary_little_endian 1.0").encode() +
     b"".join(struct.pack("<3f", *v) for v in vertices) +
     b"".join(struct.pack("<B3i", 3, *f) for f in faces))
def normal(a, b, c):
    u, v = np.subtract(b, a), np.subtract(c, a)
    return np.cross(u, v)
stl = "solid t\n"
for f in faces:
    a, b, c = (vertices[i] for i in f)
    n = normal(a, b, c)
    stl += f" facet normal {n[0]} {n[1]} {n[2]}\n  outer loop\n" + "".join(
        f"   vertex {x} {y} {z}\n" for x, y, z in (a, b, c)) + "  endloop\n endfacet\n"
seed("mesh_stl", (stl + "endsolid t\n").encode())
seed("mesh_stl", b"\0" * 80 + struct.pack("<I", len(faces)) + b"".join(
    struct.pack("<12fH", *normal(*(vertices[i] for i in f)), *sum((vertices[i] for i in f), ()), 0)
    for f in faces))
seed("mesh_surf", b"# HyperSurface 0.1 ASCII\n\nParameters {\n    Materials {\n"
     b"        Exterior { Id 1 }\n        Inside { Id 2, Color 1 0 0 }\n    }\n}\n\n"
     b"Vertices 4\n" + "".join(f"{x} {y} {z}\n" for x, y, z in vertices).encode() +
     b"Patches 1\n{\nInnerRegion Inside\nOuterRegion Exterior\nTriangles 4\n" +
     "".join(f"{a + 1} {b + 1} {c + 1}\n" for a, b, c in faces).encode() + b"}\n")
if SHARED:
    for target, suffixes in [("mesh_surf", (".surf",)), ("mesh_obj", (".obj",)),
                             ("mesh_ply", (".ply",)), ("mesh_stl", (".stl",))]:
        for path in small_files(os.path.join(SHARED, "meshes"), suffixes):
            seed(target, open(path, "rb").read())

# Projects, movie specs, presets, defaults.
for path in small_files(os.path.join(FIXTURES, "projects"), (".fluxel",)):
    seed("project", open(path, "rb").read())
channel = {"color": [0, 1, 0], "alpha": 0.5, "gamma": 1.2, "low": 0.1, "offset": 0.3,
           "high": 0.9, "shading": True, "mip": False}
project = {"format": "fluxel-project", "version": 4,
           "datasets": [{"name": "a.tif", "paths": [{"relative": "a.tif", "absolute": "/a.tif"}],
                         "channels": [channel, {"color": [1, 0, 1]}],
                         "regions": [{"name": "inside", "mesh": 0}]}],
           "meshes": [{"name": "ball", "shape": "ellipsoid", "size": [4, 4, 4]}],
           "views": [{"datasets": [0], "meshes": [0], "mode": "layered"},
                     {"datasets": [0], "mode": "composite", "camera.rotation": [10, 20, 0]}],
           "layout": "2", "sync": {"rotation": True, "zoom": False, "pan": False}}
seed("project", json.dumps(project, indent=1).encode())
movie = {"format": "fluxel-movie", "version": 1, "fps": 10, "seconds": 2, "width": 64,
         "height": 48, "orbit": {"axis": "y", "frame": "screen", "degrees": 90, "timing": "linear"},
         "time": {"first": 0, "last": 3, "per_second": 0},
         "keys": [{"time": 0, "easing": "ease-in-out", "view": {"camera.zoom": 1},
                   "channels": {"1": {"alpha": 0.1}}},
                  {"time": 1.5, "view": {"camera.rotation": [20, 60, 0]},
                   "meshes": {"0": {"opacity": 0.3}}}],
         "encoding": {"quality": 18, "bitrate_kbps": 0}}
seed("movie", json.dumps(movie, indent=1).encode())
seed("movie", json.dumps({"format": "fluxel-movie", "version": 1}).encode())
seed("preset", json.dumps({"format": "fluxel-preset", "version": 1, "name": "GFP",
                           "source_type": "uint16", "settings": channel}).encode())
seed("defaults", json.dumps({"format": "fluxel-defaults", "version": 1, "channel": channel,
                             "view": {"mode": "composite", "background": [0.1, 0.1, 0.1]}}).encode())

counts = {t: len(os.listdir(os.path.join(OUT, t))) for t in sorted(os.listdir(OUT))}
print("make_seeds: " + ", ".join(f"{t} {n}" for t, n in counts.items()))

"""Fuzz campaign, glTF and GLB (issue 24): mutated glTF files and file-reference tricks.

Seeds (every run the same, seeded): the ``punch`` and ``jump`` demos exported as box
skeletons (``.glb``; the same as ``.gltf`` with a data URI, and as ``.gltf`` with an
external ``.bin``), and ``cesium-man.glb`` and ``fox.glb`` from ``../shared/data`` when
there. Each input is one of:

- **JSON mutations**: one node of the document deleted, retyped, made an extreme number
  or deeply nested (the JSON campaign's mutator), or an index, count, offset, stride,
  component type, accessor type, interpolation, path or name set to a glTF-specific edge
  (-1, past the end, 2**31, unaligned, every node named alike, a child that is its own
  parent...); the GLB container rebuilt around the mutated JSON;
- **binary mutations**: float32 values of the buffer replaced by NaN, infinity, 3.4e38,
  -1 (a negative time), the smallest subnormal; bytes flipped, spans deleted or doubled,
  the file cut short (the GLB container's header and chunk lengths included), trailing
  bytes, a second BIN chunk;
- **file-reference tricks**: ``buffers[0].uri`` set to a path out of the folder (``../``,
  ``%2e%2e/``, ``sub/../../``, percent-encoded slashes), a symbolic link to a file outside,
  a link to ``/dev/zero``, an absolute path, ``file://`` and ``http://`` URLs, a device, a
  FIFO, a folder, ``%00``, a query or a fragment; the file outside holds a marker no
  output or message may ever contain;
- **hostile shapes**: 16,000 nodes of one name, one node past :data:`MAX_NODES`, 1 MiB of
  empty nodes, more channels than the limit.

Every input runs in-process through ``emphasis keys`` (its peak memory traced with
``tracemalloc`` and its CPU time measured: the work and memory per input); an accepted
input then runs through ``bake -o o.json``, ``export -o o.glb`` (the file kept) and
``export --boxes -o o.glb``, each exported file read back by the program's own reader.

Counted as in the JSON/BVH campaign (:mod:`benchmarks.fuzz_campaign`): tracebacks, hangs,
silent accepts (exit 0 with an output the program's reader refuses; for a reference
trick, any exit 0), bad messages, destroyed outputs, litter; and *leaks* (the marker in
any output or message) and *memory over budget* (a keys run whose traced peak exceeds
:data:`MEMORY_PER_BYTE` times the input's size plus :data:`MEMORY_ALLOWANCE`).
Targets: 0 of each.
"""

from __future__ import annotations

import base64
import json
import os
import random
import shutil
import struct
import tempfile
import time
import tracemalloc
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from benchmarks.common import Row
from benchmarks.fuzz_campaign import (
    HANG_SECONDS,
    Counts,
    _litter,
    _mutate_bytes,
    _mutate_json_tree,
    _run,
)

TITLE = "Fuzz campaign, glTF and GLB: mutated files and file-reference tricks (issue 24)"
COMMAND = "python -m benchmarks.run fuzz_gltf"
FULL_INPUTS = 600
SEED = 24
ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared" / "data"
#: A keys run's traced peak may be this many times the input's bytes...
MEMORY_PER_BYTE = 25
#: ... plus this (per-node costs up to the node limit: docs/cli.md).
MEMORY_ALLOWANCE = 32 * 2**20
MARKER = b"LEAKED-MARKER-"
_GLB_MAGIC = 0x46546C67
_JSON = 0x4E4F534A
_BIN = 0x004E4942


@dataclass
class GltfCounts(Counts):
    """The JSON/BVH campaign's counts, and what the glTF campaign adds."""

    glb_inputs: int = 0
    gltf_inputs: int = 0
    reference_tricks: int = 0
    shapes: int = 0
    leaks: int = 0
    memory_over_budget: int = 0
    largest_peak: float = 0.0
    largest_shape_rss: float = 0.0
    shape_figures: list[str] = field(default_factory=list)
    largest_peak_ratio: float = 0.0
    longest_keys_cpu: float = 0.0


# ---------------------------------------------------------------------------
# Containers


def split_glb(data: bytes) -> tuple[dict[str, Any], bytes]:
    length = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + length])
    binary = data[20 + length + 8:] if len(data) > 20 + length else b""
    return doc, binary


def glb(doc: dict[str, Any], binary: bytes | None, pad_json: bool = True) -> bytes:
    text = json.dumps(doc, separators=(",", ":"), ensure_ascii=False).encode("utf-8", "surrogatepass")
    if pad_json:
        text += b" " * (-len(text) % 4)
    chunks = [struct.pack("<II", len(text), _JSON), text]
    if binary is not None:
        data = binary + b"\0" * (-len(binary) % 4)
        chunks += [struct.pack("<II", len(data), _BIN), data]
    total = 12 + sum(len(c) for c in chunks)
    return b"".join([struct.pack("<III", _GLB_MAGIC, 2, total), *chunks])


@dataclass(frozen=True)
class Seed:
    """A valid file: its document and binary, and how it is stored (glb, data URI or bin file)."""

    name: str
    doc: dict[str, Any]
    binary: bytes
    how: str  # "glb", "data" or "bin"


def seeds() -> list[Seed]:
    from engine.demos import demo_path
    from engine.formats.gltf import glb_bytes, gltf_document
    from engine.formats.io import load_motion
    from engine.method.emphasis import emphasize

    out = []
    for name in ("punch", "jump"):
        motion = load_motion(demo_path(name))
        result = emphasize(motion)
        doc, binary = gltf_document(result, motion.baked_frames())
        doc, binary = split_glb(glb_bytes(doc, binary))
        for how in ("glb", "data", "bin"):
            out.append(Seed(name, doc, binary, how))
    for name in ("cesium-man.glb", "fox.glb"):
        path = SHARED / name
        if path.is_file():
            doc, binary = split_glb(path.read_bytes())
            out.append(Seed(name.removesuffix(".glb"), doc, binary, "glb"))
    return out


def stored(seed: Seed, doc: dict[str, Any], binary: bytes, how: str | None = None) -> dict[str, bytes]:
    """The files (name -> bytes) of ``doc`` and ``binary`` stored as ``how`` (default the seed's)."""
    how = how or seed.how
    if how == "glb":
        return {"in.glb": glb(doc, binary)}
    doc = json.loads(json.dumps(doc))
    buffers = doc.get("buffers")
    if isinstance(buffers, list) and buffers and isinstance(buffers[0], dict) and "uri" not in buffers[0]:
        if how == "data":
            buffers[0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(binary).decode()
        else:
            buffers[0]["uri"] = "in.bin"
    text = json.dumps(doc, ensure_ascii=False).encode("utf-8", "surrogatepass")
    return {"in.gltf": text, **({"in.bin": binary} if how == "bin" else {})}


# ---------------------------------------------------------------------------
# Mutations

_EDGES: list[Any] = [-1, 0, 1, 3, 2**31, 2**63, 10**40, 1e308, -1e308, 0.5, True, None, "x", "", [], {},
                     5120, 5121, 5123, 5125, 5126, 34962, "SCALAR", "VEC3", "VEC4", "MAT4", "STEP",
                     "CUBICSPLINE", "LINEAR", "weights", "scale", "rotation", "a\nb", "\ud800", 251, 7]
_KEYS = ("bufferView", "byteOffset", "byteLength", "byteStride", "count", "componentType", "type",
         "input", "output", "sampler", "node", "path", "interpolation", "buffer", "children", "name",
         "translation", "rotation", "scale", "matrix", "joints", "skeleton", "scene", "nodes", "normalized",
         "sparse", "min", "max", "extras", "mesh", "skin")


def _places(doc: Any) -> list[tuple[Any, Any]]:
    out: list[tuple[Any, Any]] = []
    stack = [doc]
    while stack:
        n = stack.pop()
        items = n.items() if isinstance(n, dict) else enumerate(n) if isinstance(n, list) else ()
        for k, v in items:
            out.append((n, k))
            stack.append(v)
    return out


def mutate_document(doc: dict[str, Any], rng: random.Random) -> dict[str, Any]:
    doc = json.loads(json.dumps(doc))
    kind = rng.randrange(6)
    if kind == 0:  # the JSON campaign's tree mutation
        text = _mutate_json_tree(json.dumps(doc).encode(), rng)
        try:
            mutated = json.loads(text)
        except (ValueError, RecursionError):
            return doc
        return mutated if isinstance(mutated, dict) else doc
    places = [(p, k) for p, k in _places(doc) if isinstance(p, dict) and k in _KEYS]
    if kind == 1 and places:  # a glTF field set to an edge
        parent, key = rng.choice(places)
        parent[key] = rng.choice(_EDGES)
    elif kind == 2 and places:  # a glTF field off by a little
        parent, key = rng.choice(places)
        value = parent[key]
        if isinstance(value, int) and not isinstance(value, bool):
            parent[key] = value + rng.choice((-4, -1, 1, 2, 4, 1000))
        else:
            parent[key] = rng.choice(_EDGES)
    elif kind == 3 and isinstance(doc.get("nodes"), list) and doc["nodes"]:  # tree tricks
        nodes = doc["nodes"]
        i = rng.randrange(len(nodes))
        trick = rng.randrange(4)
        if trick == 0:
            for n in nodes:
                if isinstance(n, dict):
                    n["name"] = "same"
        elif trick == 1 and isinstance(nodes[i], dict):
            nodes[i]["children"] = [*nodes[i].get("children", []), i]  # its own child
        elif trick == 2 and isinstance(nodes[i], dict):
            kids = nodes[i].get("children") or [0]
            nodes[i]["children"] = [*kids, kids[0]]  # a child listed twice
        else:
            nodes.extend(json.loads(json.dumps(nodes[: rng.randrange(1, 4)])))  # copies: two parents
    elif kind == 4:  # fields deleted
        for parent, key in rng.sample(places, min(len(places), rng.choice((1, 3)))):
            parent.pop(key, None)
    else:  # an animation's channels pointed elsewhere
        for a in doc.get("animations") or []:
            for ch in (a.get("channels") or []) if isinstance(a, dict) else []:
                if isinstance(ch, dict) and isinstance(ch.get("target"), dict) and rng.random() < 0.3:
                    ch["target"]["node"] = rng.choice((-1, 0, 10**6, None, "0"))
    return doc


_FLOATS = [float("nan"), float("inf"), float("-inf"), 3.4e38, -3.4e38, -1.0, 1e-45, 0.0, 1e30]


def mutate_binary(binary: bytes, rng: random.Random) -> bytes:
    if not binary:
        return binary
    data = bytearray(binary)
    if rng.random() < 0.6:
        for _ in range(rng.choice((1, 4, 32))):
            at = rng.randrange(len(data) // 4) * 4
            data[at:at + 4] = struct.pack("<f", rng.choice(_FLOATS)) if rng.random() < 0.8 else \
                struct.pack("<f", -rng.random())
        return bytes(data)
    return _mutate_bytes(bytes(data), rng, [b"\0" * 4, b"\xff" * 4, b"\x7f\x80\0\0"])


def mutate_container(data: bytes, rng: random.Random) -> bytes:
    kind = rng.randrange(6)
    if kind == 0:  # a declared length changed
        at = rng.choice((8, 12))
        value = struct.unpack_from("<I", data, at)[0] + rng.choice((-8, -4, -1, 1, 4, 2**31))
        return data[:at] + struct.pack("<I", value % 2**32) + data[at + 4:]
    if kind == 1:  # trailing bytes
        return data + b"\0" * rng.choice((1, 3, 4, 8))
    if kind == 2:  # a second BIN chunk, or an unknown chunk
        extra = struct.pack("<II", 4, rng.choice((_BIN, 0x12345678, _JSON))) + b"\0\0\0\0"
        total = len(data) + len(extra)
        return data[:8] + struct.pack("<I", total) + data[12:] + extra
    if kind == 3:  # cut short
        return data[:rng.randrange(len(data))]
    if kind == 4:  # the version
        return data[:4] + struct.pack("<I", rng.choice((0, 1, 3))) + data[8:]
    return _mutate_bytes(data, rng, [b"glTF", b"JSON", b"BIN\0", b"\0" * 4])


TRICKS = ["../outside.bin", "%2e%2e/outside.bin", "%2E%2E%2Foutside.bin", "sub/../../outside.bin",
          "link.bin", "zero.bin", "/etc/passwd", "{outside}", "file:///etc/passwd",
          "http://example.com/b.bin", "//example.com/b.bin", "/dev/zero", "/dev/stdin", "fifo.bin", "sub",
          ".", "..", "in.bin%00.png", "%00", "in.bin?x=1", "in.bin#f", "..%2foutside.bin",
          "sub%2f..%2f..%2foutside.bin", "~/outside.bin", "C:\\outside.bin", "\\\\server\\share\\b.bin",
          "data:application/octet-stream,abc", "data:;base64,!!!!", "missing.bin"]


def trick_folder(folder: Path) -> None:
    """The files the tricks point at: a marked file outside the input's folder, links, a FIFO."""
    outside = folder.parent / "outside.bin"
    outside.write_bytes(MARKER * 4096)
    (folder / "sub").mkdir(exist_ok=True)
    for name, target in (("link.bin", outside), ("zero.bin", Path("/dev/zero"))):
        if not (folder / name).is_symlink():
            (folder / name).symlink_to(target)
    if not (folder / "fifo.bin").exists():
        os.mkfifo(folder / "fifo.bin")


def hostile_shapes() -> Iterator[tuple[str, bytes]]:
    from engine.formats.gltf_import import MAX_CHANNELS, MAX_NODES

    head = '{"asset":{"version":"2.0"},"nodes":['
    yield "in.gltf", (head + ",".join(['{"name":"a"}'] * 16_000) + "]}").encode()
    yield "in.gltf", (head + ",".join(["{}"] * (MAX_NODES + 1)) + "]}").encode()
    yield "in.gltf", (head + ",".join(["{}"] * (2**20 // 3)) + "]}").encode()
    channels = ",".join(['{"sampler":0,"target":{"node":0,"path":"rotation"}}'] * (MAX_CHANNELS + 1))
    yield "in.gltf", (head + '{}],"animations":[{"samplers":[],"channels":[' + channels + "]}]}").encode()


def mutated_inputs(count: int, seed: int) -> Iterator[tuple[str, dict[str, bytes]]]:
    """``count`` (kind, files) inputs, seeded; kind: json, binary, container, reference, shape."""
    rng = random.Random(seed)
    base = seeds()
    shapes = list(hostile_shapes())
    for i in range(count):
        if i % 250 == 0:
            name, data = shapes[(i // 250) % len(shapes)]
            yield "shape", {name: data}
            continue
        # The real characters are large: one input in ten is mutated from one of them.
        small = [s for s in base if s.name in ("punch", "jump")]
        s = rng.choice(base if rng.random() < 0.1 else small)
        kind = rng.choice(("json", "json", "binary", "container", "reference"))
        if kind == "json":
            doc = s.doc
            for _ in range(rng.choice((1, 1, 2))):
                doc = mutate_document(doc, rng)
            yield kind, stored(s, doc, s.binary)
        elif kind == "binary":
            yield kind, stored(s, s.doc, mutate_binary(s.binary, rng))
        elif kind == "container":
            yield kind, {"in.glb": mutate_container(glb(s.doc, s.binary), rng)}
        else:
            doc = json.loads(json.dumps(s.doc))
            files = stored(Seed(s.name, doc, s.binary, "bin"), doc, s.binary)
            gltf = json.loads(files["in.gltf"])
            gltf["buffers"][0]["uri"] = rng.choice(TRICKS)
            files["in.gltf"] = json.dumps(gltf).encode()
            files.pop("in.bin", None)
            yield kind, files


# ---------------------------------------------------------------------------
# Running


def _keys_traced(counts: GltfCounts, path: Path, size: int) -> int | None:
    tracemalloc.start()
    cpu = time.process_time()
    try:
        status = _run(counts, ["keys", str(path)], [str(path)], None)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    spent = time.process_time() - cpu
    counts.longest_keys_cpu = max(counts.longest_keys_cpu, spent)
    counts.largest_peak = max(counts.largest_peak, peak)
    counts.largest_peak_ratio = max(counts.largest_peak_ratio, peak / max(size, 1))
    if peak > MEMORY_PER_BYTE * size + MEMORY_ALLOWANCE:
        counts.failure("memory_over_budget", f"{path.name} ({size:,} bytes): traced peak {peak:,} bytes")
    return status


def _child_keys(path: Path) -> tuple[int, str, int]:
    """``emphasis keys PATH`` in a child process: its status, stderr and peak RSS (bytes)."""
    import subprocess
    import sys

    # Measured by /usr/bin/time, a small process: a child forked from this campaign's process
    # would count this process's resident memory, inherited at the fork, in its own peak.
    report = path.with_name("rss.txt")
    argv = [sys.executable, "-m", "app.cli.main", "keys", str(path)]
    timed = Path("/usr/bin/time").is_file()
    child = subprocess.Popen(["/usr/bin/time", "-f", "%M", "-o", str(report), *argv] if timed else argv,
                             cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    assert child.stderr is not None
    err = child.stderr.read().decode("utf-8", "replace")
    _, status, usage = os.wait4(child.pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if timed:
        peak = int(report.read_text().split()[-1]) * 1024
        report.unlink()
        err = "\n".join(line for line in err.splitlines() if not line.startswith("Command exited")) + \
            ("\n" if err.strip() else "")
    else:
        peak = usage.ru_maxrss * 1024
    return code, err, peak


def _shape(counts: GltfCounts, path: Path, size: int, baseline: int) -> int:
    """A hostile shape: run in a child so its whole peak RSS (beyond a trivial run's) is measured
    without tracemalloc's cost, and its CPU time is its own."""
    counts.runs += 1
    start = time.perf_counter()
    status, err, rss = _child_keys(path)
    elapsed = time.perf_counter() - start
    counts.longest_run = max(counts.longest_run, elapsed)
    if elapsed > HANG_SECONDS:
        counts.failure("hangs", f"keys {path.name} ({size:,} bytes): {elapsed:.1f} s")
    if status == 2 and (err.count("\n") != 1 or "Traceback" in err):
        counts.failure("bad_messages", f"keys {path.name}: {err[:300]!r}")
    elif status not in (0, 2):
        counts.failure("tracebacks", f"keys {path.name}: exit {status}: {err[-300:]}")
    beyond = max(rss - baseline, 0)
    counts.largest_shape_rss = max(counts.largest_shape_rss, beyond)
    counts.shape_figures.append(f"{size:,} bytes: exit {status}, {elapsed:.1f} s, "
                                f"{beyond / 2**20:.0f} MB beyond a trivial run")
    if beyond > MEMORY_PER_BYTE * size + MEMORY_ALLOWANCE:
        counts.failure("memory_over_budget", f"keys {path.name} ({size:,} bytes): peak RSS {rss:,} bytes")
    return status


def _leaked(counts: GltfCounts, where: str, data: bytes) -> None:
    if MARKER in data or MARKER.decode() in data.decode("utf-8", "replace"):
        counts.failure("leaks", where)


def _exports(counts: GltfCounts, path: Path, folder: Path) -> None:
    from engine.errors import EmphasisError
    from engine.formats.io import load_motion

    for argv, out in ((["bake", str(path)], folder / "o.json"), (["export", str(path)], folder / "o.glb"),
                      (["export", str(path), "--boxes"], folder / "o.glb")):
        full = [argv[0], argv[1], "-o", str(out), *argv[2:]]
        status = _run(counts, full, [str(path), str(out)], out)
        if status == 0 and out.suffix == ".glb":
            try:
                load_motion(out)
            except EmphasisError as exc:
                counts.failure("silent_accepts", f"{' '.join(full)}: the export does not read back: {exc}")
        if out.exists():
            _leaked(counts, " ".join(full), out.read_bytes())
        out.unlink(missing_ok=True)


def fuzz(counts: GltfCounts, count: int, seed: int, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    trick_folder(folder)
    baseline: int | None = None
    for kind, files in mutated_inputs(count, seed):
        counts.inputs += 1
        if kind == "reference" and b'"{outside}"' in files["in.gltf"]:
            outside = json.dumps(str(folder.parent / "outside.bin")).encode()
            files["in.gltf"] = files["in.gltf"].replace(b'"{outside}"', outside)  # an absolute path
        for name, data in files.items():
            (folder / name).write_bytes(data)
        main = folder / next(n for n in files if n.startswith("in.gl"))
        setattr(counts, f"{main.suffix[1:]}_inputs", getattr(counts, f"{main.suffix[1:]}_inputs") + 1)
        counts.reference_tricks += kind == "reference"
        counts.shapes += kind == "shape"
        size = sum(len(d) for d in files.values())
        if kind == "shape":
            if baseline is None:
                (folder / "trivial.gltf").write_text('{"asset":{"version":"2.0"},"nodes":[{}]}')
                baseline = _child_keys(folder / "trivial.gltf")[2]
            status = _shape(counts, main, size, baseline)
        else:
            status = _keys_traced(counts, main, size)
        if status == 0 and kind == "reference":
            uri = json.loads(files["in.gltf"])["buffers"][0]["uri"]
            counts.failure("silent_accepts", f"a reference trick was read: {uri!r}")
        if status == 0 and kind != "shape":
            counts.accepted += 1
            _exports(counts, main, folder)
        for name in files:
            (folder / name).unlink(missing_ok=True)
        for name in _litter(folder):
            (folder / name).unlink()


def _messages_leak_check(counts: GltfCounts) -> None:
    """The marker in any example message counted (the examples hold the first message of each kind)."""
    for what, text in counts.examples.items():
        if MARKER.decode() in text:
            counts.failure("leaks", f"in a {what} message")


def campaign(inputs: int, seed: int = SEED) -> GltfCounts:
    counts = GltfCounts()
    folder = Path(tempfile.mkdtemp(prefix="emphasis-fuzz-gltf-"))
    try:
        fuzz(counts, inputs, seed, folder / "inputs")
        _messages_leak_check(counts)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return counts


def rows(c: GltfCounts) -> list[Row]:
    def zero(name: str, key: str, unit: str = "runs") -> Row:
        value = getattr(c, key)
        return Row(name, value, unit, "0", value == 0, c.examples.get(key, ""))

    return [
        Row("mutated glTF inputs", c.inputs, "files", f">= {FULL_INPUTS:,}", c.inputs >= FULL_INPUTS,
            f"{c.glb_inputs} .glb, {c.gltf_inputs} .gltf; {c.reference_tricks} file-reference tricks, "
            f"{c.shapes} hostile shapes; {c.accepted} accepted by the reader and run through bake, export "
            "and export --boxes"),
        Row("command runs", c.runs, "runs"),
        zero("tracebacks", "tracebacks"),
        zero(f"hangs (over {HANG_SECONDS} s)", "hangs"),
        Row("longest run", c.longest_run, "s", f"< {HANG_SECONDS} s", c.longest_run < HANG_SECONDS),
        Row("most CPU time of one keys run", c.longest_keys_cpu, "s"),
        zero("silent accepts (exit 0 with an output refused, or a reference trick read)", "silent_accepts"),
        zero("bad messages (not one line naming the file)", "bad_messages"),
        zero("destroyed outputs", "destroyed_outputs"),
        zero("litter after a run", "litter"),
        zero("leaks (bytes of a file outside the folder in an output or message)", "leaks"),
        Row("largest traced peak of one keys run", c.largest_peak / 2**20, "MiB"),
        Row("largest traced peak per input byte", c.largest_peak_ratio, "x", "",
            note="small files: the fixed allowance dominates"),
        Row("largest peak RSS of a hostile shape's keys run, beyond a trivial run",
            c.largest_shape_rss / 2**20, "MiB", note="; ".join(c.shape_figures[:4])),
        zero(f"keys runs over {MEMORY_PER_BYTE} x the input + {MEMORY_ALLOWANCE // 2**20} MiB",
             "memory_over_budget"),
    ]


def run(inputs: int = FULL_INPUTS) -> list[Row]:
    """The full glTF campaign (``make fuzz``)."""
    return rows(campaign(inputs))

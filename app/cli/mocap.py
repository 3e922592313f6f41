"""``emphasis import`` (BVH to a motion file) and ``emphasis export`` (a motion to glTF).

Baking to BVH is ``emphasis bake IN -o OUT.bvh`` (the ``.bvh`` bake writer lives in
:mod:`engine.formats.bvh`). The formats and the key extraction are described in ``docs/bvh.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from app.cli.allocator import keep_freed_memory
from app.cli.batch import add_batch_flags, batched
from app.cli.common import CliError, add_keys_flag, add_rate_flags, load_input
from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS, ROTATION_TOLERANCE, parse_keys_mode
from engine.errors import BakeError, EmphasisError
from engine.formats.files import check_output, escaped
from engine.formats.motion_stream import write_motion_file
from engine.model.motion import Motion

if TYPE_CHECKING:  # the glTF writers and the emphasis are imported by export, which uses them
    from engine.method.emphasis import EmphasisResult

__all__ = ["add_keys_flag", "load_with_keys", "register"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``import`` and ``export`` to the ``emphasis`` parser."""
    imp = subparsers.add_parser(
        "import", help="convert a BVH capture into a keyframed motion file",
        description="Read a BVH file, extract keys from its dense channels and write a motion "
        "file (JSON, docs/file-format.md). The JSON holds the keys only (by default whole-body "
        f"key poses); with --keys auto they stay within {ROTATION_TOLERANCE:g} degrees of the capture.",
    )
    imp.add_argument("file", metavar="IN.bvh", help="a BVH file")
    imp.add_argument("-o", "--output", required=True, metavar="OUT.json", help="the motion file to write")
    add_keys_flag(imp)
    add_rate_flags(imp)
    imp.set_defaults(func=run_import)

    exp = subparsers.add_parser(
        "export", help="write the emphasised animation as glTF 2.0: the glTF file given, kept whole, "
        "or (BVH and motion files) a box skeleton (.glb)",
        description="For glTF input (.glb, .gltf): the input file with everything in it kept (meshes, "
        "skins, materials, textures, cameras, other animations, extras), the emphasised animation "
        "added beside the one read as '<name> (emphasised)', or in its place with --replace; the "
        "output may be .glb or .gltf. For BVH and motion files (or with --boxes): a binary glTF 2.0 "
        "file, one node per object with a box mesh, and two animations, 'emphasised' (rotations, "
        "translations, the shape emphasis as scale) and 'original'. Times are in seconds.",
    )
    exp.add_argument("file", metavar="IN", nargs="+",
                     help="glTF files (.glb, .gltf), motion files (.json or .bvh), globs or bundled demos' "
                     "names; several need -o DIR/")
    exp.add_argument("-o", "--output", required=True, metavar="OUT.glb",
                     help="the .glb (or, for glTF input, .gltf) file to write, or a folder DIR/ "
                     "(one DIR/NAME.glb per input)")
    exp.add_argument("--replace", action="store_true",
                     help="glTF input: the emphasised animation replaces the one read (same name and place) "
                     "instead of being added beside it")
    exp.add_argument("--boxes", action="store_true",
                     help="glTF input: write the box skeleton (as for BVH) instead of the file given")
    add_keys_flag(exp)
    add_rate_flags(exp)
    add_batch_flags(exp, [".glb", ".gltf"])
    exp.set_defaults(func=batched("export", run_export, [".glb", ".gltf"]))


def load_with_keys(path: str, args: argparse.Namespace) -> Motion:
    """Load ``path`` with the ``--keys`` mode and apply the rate flags (:func:`app.cli.common.load_input`)."""
    return load_input(path, args)


def _check_output(output: str, suffix: str, input_file: str) -> Path:
    target = Path(output)
    if target.suffix.lower() != suffix:
        raise CliError(f"{target}: the output must end in {suffix}")
    if not target.parent.is_dir():
        raise CliError(f"{target}: no such folder {str(target.parent)!r}")
    check_output(target, [input_file])
    return target


def run_import(args: argparse.Namespace) -> int:
    """``emphasis import IN.bvh -o OUT.json [--keys MODE]``."""
    if Path(args.file).suffix.lower() not in (".bvh", ".gltf", ".glb"):
        raise CliError(f"{args.file}: import reads BVH (.bvh) and glTF (.gltf, .glb) files")
    target = _check_output(args.output, ".json", args.file)
    keep_freed_memory()  # the capture's arrays come and go: their pages are reused
    motion = load_with_keys(args.file, args)
    try:
        write_motion_file(motion, target)
    except OSError as exc:
        raise CliError(f"{target}: cannot write: {exc.strerror or exc}") from None
    except EmphasisError as exc:  # a number the reader would refuse
        raise CliError(f"{target}: cannot write: {exc}") from None
    keys = sum(len(c) for c in motion.rotations.values())
    frames = motion.capture.frames.size if motion.capture is not None else 0
    print(f"wrote {target}: {len(motion.skeleton)} objects, {len(motion.rotations)} rotation channels, "
          f"{keys} keys from {frames} frames (keys {args.keys or parse_keys_mode(DEFAULT_CAPTURE_KEYS)})")
    return 0


def run_export(args: argparse.Namespace) -> int:
    """``emphasis export IN -o OUT.glb`` (``OUT.gltf`` for glTF input; ``--replace``, ``--boxes``)."""
    from engine.formats.gltf import export_frames, write_glb
    from engine.formats.gltf_keep import KEPT_SUFFIXES
    from engine.method.emphasis import emphasize

    is_gltf = Path(args.file).suffix.lower() in KEPT_SUFFIXES and Path(args.file).exists()
    boxes = bool(getattr(args, "boxes", False))
    replace = bool(getattr(args, "replace", False))
    if not is_gltf and replace:
        raise CliError(f"{args.file}: --replace applies to glTF input (.gltf, .glb) only")
    if boxes and replace:
        raise CliError("--replace and --boxes: the box skeleton has no original animation to replace")
    suffix = Path(args.output).suffix.lower()
    if is_gltf and not boxes and suffix in KEPT_SUFFIXES:
        target = _check_output(args.output, suffix, args.file)
    elif suffix == ".gltf":
        raise CliError(f"{args.output}: the output must end in .glb (a box skeleton; .gltf output is for "
                       "glTF input without --boxes)")
    else:
        target = _check_output(args.output, ".glb", args.file)
    motion = load_with_keys(args.file, args)
    result = emphasize(motion)
    if is_gltf and not boxes:
        return _export_kept(args.file, result, target, replace)
    try:
        frames = export_frames(result)
    except BakeError as exc:
        raise CliError(f"{args.file}: {exc}") from None
    try:
        write_glb(result, frames, target)
    except OSError as exc:
        raise CliError(f"{target}: cannot write: {exc.strerror or exc}") from None
    print(f"wrote {target} ({len(motion.skeleton)} nodes, {frames.size} frames at {motion.fps:g} fps)")
    return 0


def _export_kept(source: str, result: EmphasisResult, target: Path, replace: bool) -> int:
    from engine.formats.gltf_keep import write_kept_gltf

    try:
        made = write_kept_gltf(result, source, target, replace=replace)
    except OSError as exc:
        raise CliError(f"{target}: cannot write: {exc.strerror or exc}") from None
    how = "in place of the original" if made.replaced else "beside the original"
    print(f"wrote {target}: {escaped(source)} kept, animation {made.animation!r} {how} "
          f"(animations[{made.index}], {made.channels} channels, {made.frames} frames at "
          f"{result.motion.fps:g} fps)")
    return 0

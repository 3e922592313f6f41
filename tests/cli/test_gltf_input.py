"""Every reading command takes glTF input (``--animation NAME|INDEX``, ``--keys`` for dense files)."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.formats.motion_json import load_motion_json
from tests.cli.helpers import run
from tests.engine.formats.gltf_helpers import write
from tests.engine.formats.test_gltf_import import dense_scene


@pytest.fixture
def walk(tmp_path: Path) -> Path:
    return write(dense_scene(), tmp_path / "walk")


def test_keys_reads_the_chosen_animation(walk: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(capsys, "keys", str(walk), "--animation", "other", "--keys", "all")
    assert status == 0, err
    status, out_walk, err = run(capsys, "keys", str(walk), "--animation", "0")
    assert status == 0, err
    arm = [line.split() for line in out.splitlines() if line.startswith("arm ")]
    assert arm == [["arm", "spine", "-", "(no", "keys)"]]  # "other" leaves the arm alone
    assert sum(line.startswith("arm ") for line in out_walk.splitlines()) == 3


def test_unknown_animation_is_one_error(walk: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "keys", str(walk), "--animation", "run")
    assert status != 0
    assert f"{walk}: animations: no animation called 'run'" in err
    assert "Traceback" not in err


def test_animation_flag_refused_for_other_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "keys", "punch", "--animation", "0")
    assert status != 0 and "applies to glTF input" in err


def test_import_writes_a_motion_file_from_gltf(walk: Path, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "walk.json"
    status, _, err = run(capsys, "import", str(walk), "-o", str(out), "--animation", "walk")
    assert status == 0, err
    assert load_motion_json(out).skeleton.names == ("hips", "spine", "arm", "hand")


DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"


@pytest.mark.parametrize("name", ["cesium-man.glb", "fox.glb"])
def test_real_files_read_with_one_note(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = DATA / name
    if not path.exists():
        pytest.skip(f"{path} is absent (the shared data folder)")
    status, out, err = run(capsys, "keys", str(path))
    assert status == 0, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"emphasis keys: note: {path}: ")
    assert "of uniform or constant read as such" in lines[0]
    assert out.startswith(f"{path}: 2") and "objects" in out.splitlines()[0]
    status, _, err = run(capsys, "bake", str(path), "-o", str(tmp_path / "baked.json"))
    assert status == 0, err
    status, _, err = run(capsys, "export", str(path), "-o", str(tmp_path / "out.glb"))
    assert status == 0, err


def test_buffer_outside_the_folder_is_one_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "in"
    folder.mkdir()
    (tmp_path / "secret.txt").write_bytes(b"SECRETBYTES" * 400)
    path = write(dense_scene(), folder / "walk", "external")
    text = path.read_text().replace('"walk.bin"', '"%2e%2e/secret.txt"')
    path.write_text(text)
    out = tmp_path / "leak.json"
    status, _, err = run(capsys, "bake", str(path), "--keys", "all", "--no-plant", "-o", str(out))
    assert status == 2 and not out.exists()
    assert err.count("\n") == 1 and "'%2e%2e/secret.txt' leads outside" in err
    assert "SECRETBYTES" not in err and "Traceback" not in err

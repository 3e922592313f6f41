"""``emphasis demos|keys|sites|scales``: the documented JSON, readable tables, --help,
user errors as one line with exit status 2; Fig. 7 and Fig. 8 through the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from app.cli.main import main
from engine.demos import demo_names, demo_path
from tests.cli.helpers import run

ROOT = Path(__file__).resolve().parents[2]
ARCH = str(demo_path("arch-and-spread"))
PUNCH = str(demo_path("punch"))


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> Any:
    status, out, err = run(capsys, *argv, "--json")
    assert (status, err) == (0, "")
    return json.loads(out)


def test_demos_lists_every_bundled_motion(capsys: pytest.CaptureFixture[str]) -> None:
    doc = run_json(capsys, "demos")
    assert [d["name"] for d in doc] == demo_names()
    assert doc[0]["description"].startswith("Paper Fig. 7") and Path(doc[0]["path"]).is_file()
    status, out, _ = run(capsys, "demos")
    assert status == 0 and out.splitlines()[0].split() == ["name", "description", "path"]
    assert "punch" in out


def test_keys_json_is_exactly_the_documented_shape(capsys: pytest.CaptureFixture[str]) -> None:
    doc = run_json(capsys, "keys", PUNCH)
    assert set(doc) == {"fps", "objects"} and doc["fps"] == 24.0
    assert doc["objects"]["waist"] == {"parent": None, "axes": {"y": [[0, 0], [8, -10], [16, 5], [24, 0]]}}
    assert doc["objects"]["forearm_l"] == {"parent": "upper_arm_l",
                                           "axes": {"x": [[0, -110], [8, 0], [16, -130], [24, -110]]}}
    assert doc["objects"]["head"] == {"parent": "chest", "axes": {}}  # only axes that have keys
    assert list(doc["objects"]["upper_arm_l"]["axes"]) == ["x", "z"]


def test_sites_json_reproduces_fig7(capsys: pytest.CaptureFixture[str]) -> None:
    doc = run_json(capsys, "sites", ARCH)
    assert doc and all(set(d) == {"object", "axis", "kind", "key", "time", "angle"} for d in doc)
    assert {(d["kind"], d["key"], d["time"]) for d in doc} == {
        ("anticipation", 0, 4.0), ("turn", 1, 16.0), ("reaction", 2, 28.0)}
    chest = [(d["kind"], d["angle"]) for d in doc if d["object"] == "chest"]
    assert chest == [("anticipation", 7.5), ("turn", -37.5), ("reaction", 7.5)]


def test_sites_rate_flags_override_the_file(capsys: pytest.CaptureFixture[str]) -> None:
    doc = run_json(capsys, "sites", ARCH, "--t-rate", "1", "--a-rate", "0.2")
    chest = [(d["kind"], d["time"], d["angle"]) for d in doc if d["object"] == "chest"]
    # T_p = 0 + 16/2 * 1 = 8, Theta_p = 0 + 30/2 * 0.2 = 3; Theta_t = -30 - 15 * 0.2 = -33
    assert chest == [("anticipation", 8.0, 3.0), ("turn", 16.0, -33.0), ("reaction", 24.0, 3.0)]
    assert run_json(capsys, "sites", ARCH, "--t-rate", "0", "--a-rate", "0", "--no-turn") == []
    doc = run_json(capsys, "sites", ARCH, "--no-anticipation")
    assert {d["kind"] for d in doc} == {"turn", "reaction"}


def test_scales_json_reproduces_fig8(capsys: pytest.CaptureFixture[str]) -> None:
    doc = run_json(capsys, "scales", PUNCH)
    assert all(set(d) == {"object", "key", "time", "size", "check", "axis"} for d in doc)
    forearm = {d["time"]: (d["size"], d["check"], d["axis"]) for d in doc if d["object"] == "forearm_l"}
    upper = {d["time"]: (d["size"], d["check"]) for d in doc if d["object"] == "upper_arm_l"}
    assert forearm[8.0] == (pytest.approx(1.275), 1, "x") and forearm[16.0] == (pytest.approx(0.675), -1, "x")
    assert upper[8.0] == (pytest.approx(1.1), 1) and upper[16.0] == (pytest.approx(0.8625), -1)
    assert forearm[0.0][0] == 1.0 and forearm[24.0][0] == 1.0
    assert "waist" not in {d["object"] for d in doc}  # the root has no interior angle
    doubled = run_json(capsys, "scales", PUNCH, "--shape-rate", "0.04")
    assert [d["size"] for d in doubled if d["object"] == "forearm_l"] == pytest.approx([1, 1.55, 0.35, 1])
    no_squash = run_json(capsys, "scales", PUNCH, "--no-squash")
    assert [d["size"] for d in no_squash if d["object"] == "forearm_l"] == pytest.approx([1, 1.275, 1, 1])


def test_tables_without_json(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "sites", ARCH)
    lines = out.splitlines()
    assert status == 0 and "t_rate 0.5, a_rate 0.5, 27 control points" in lines[0]
    assert lines[1].split() == ["object", "axis", "kind", "key", "time", "angle"]
    assert lines[2].split() == ["waist", "x", "anticipation", "0", "4", "2.5"]
    status, out, _ = run(capsys, "scales", PUNCH)
    row = next(line.split() for line in out.splitlines() if line.startswith("forearm_l") and " 8 " in line)
    assert row == ["forearm_l", "1", "8", "1.275", "+1", "x"]
    status, out, _ = run(capsys, "keys", PUNCH)
    assert "forearm_l    upper_arm_l  x     0:-110  8:0  16:-130  24:-110" in out
    assert "head" in out and "(no keys)" in out


@pytest.mark.parametrize("command", ["demos", "keys", "sites", "scales"])
def test_help_everywhere(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        main([command, "--help"])
    assert caught.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: emphasis {command}") and "--json" in out


def one_line_error(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    try:
        status = main(list(argv))
    except SystemExit as exc:  # argparse usage errors
        status = int(exc.code or 0)
    out, err = capsys.readouterr()
    assert (status, out) == (2, ""), err
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


def test_user_errors_are_one_line_with_status_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "missing.json"
    assert one_line_error(capsys, "keys", str(missing)) == f"emphasis keys: error: {missing}: no such file\n"
    bad = tmp_path / "bad.json"
    doc = json.loads(demo_path("punch").read_text(encoding="utf-8"))
    doc["objects"][4]["keys"]["x"][0][1] = float("nan")
    bad.write_text(json.dumps(doc), encoding="utf-8")  # json writes NaN
    err = one_line_error(capsys, "sites", str(bad))
    assert err == (f"emphasis sites: error: {bad}: objects[4].keys.x[0][1]: "
                   "expected a finite number, found NaN\n")
    err = one_line_error(capsys, "sites", ARCH, "--t-rate", "3")
    assert err == "emphasis sites: error: t_rate must lie in [0, 1], got 3\n"
    err = one_line_error(capsys, "scales", PUNCH, "--shape-rate", "-1")
    assert "shape_rate must be >= 0" in err
    err = one_line_error(capsys, "sites", ARCH, "--a-rate", "lots")
    assert err.startswith("emphasis sites: error: argument --a-rate: invalid float value: 'lots'")
    assert one_line_error(capsys, "keys").startswith("emphasis keys: error: the following arguments")


def test_installed_console_script(tmp_path: Path) -> None:
    script = Path(sys.executable).parent / "emphasis"
    if not script.is_file():
        pytest.skip(f"console script not installed next to {sys.executable}")
    done = subprocess.run([str(script), "scales", PUNCH, "--json"], capture_output=True, text=True,
                          check=False, cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    sizes = {(d["object"], d["time"]): d["size"] for d in json.loads(done.stdout)}
    assert sizes[("forearm_l", 8.0)] == pytest.approx(1.275)
    assert sizes[("forearm_l", 16.0)] == pytest.approx(0.675)
    done = subprocess.run([str(script), "sites", ARCH, "--json"], capture_output=True, text=True,
                          check=False, timeout=120)
    assert sorted({d["time"] for d in json.loads(done.stdout)}) == [4.0, 16.0, 28.0]
    done = subprocess.run([str(script), "keys", str(tmp_path / "nope.json")], capture_output=True,
                          text=True, check=False, timeout=120)
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == f"emphasis keys: error: {tmp_path / 'nope.json'}: no such file\n"


def test_table_cells_are_compact_and_never_negative_zero() -> None:
    from app.cli.inspect import format_cell

    assert [format_cell(v) for v in (-1e-9, 1.27500001, -37.5, 4.0, None, 3)] == [
        "0", "1.275", "-37.5", "4", "-", "3"]

"""The command line: JSON output, plots, and one-line errors for bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from wheelhop.analysis.cli import main


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    """Run the CLI in a fresh interpreter, as a user would."""
    return subprocess.run([sys.executable, "-m", "wheelhop.analysis.cli", *args], capture_output=True, text=True)


def test_statics_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["statics", "--json", "--plot", str(tmp_path / "s.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("u1", "u2", "T", "dz0", "dC0", "wC0"):
        assert key in data
    assert len(data["T"]) == 5
    assert data["dz0"] == pytest.approx(0.024525)
    assert (tmp_path / "s.png").stat().st_size > 1000


def test_set_applies_to_statics(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["statics", "--json", "--set", "N=2", "--set", "k2=900000"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["T"]) == 2 and data["dz0"] == pytest.approx(2000 * 9.81 / 900000)


def test_params_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "car.toml"
    path.write_text("[vehicle]\nm1 = 1000\n")
    assert main(["statics", "--json", "--params", str(path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["u1"] - data["u2"] == pytest.approx(1000 * 9.81 / 246000)


@pytest.mark.parametrize(
    "args,message",
    [
        (["statics", "--set", "m1=-1"], "m1 = -1.0: must be > 0"),
        (["statics", "--set", "bogus=1"], "bogus: unknown parameter; valid names are"),
        (["statics", "--set", "N=x"], "N = 'x': must be an integer"),
        (["statics", "--params", "/nonexistent/p.toml"], "cannot be read"),
        (["statics", "--plot", "out.xyz"], "extension must be one of"),
        (["export", "--format", "xls", "--out", "d"], "invalid choice: 'xls'"),
        (["nosuchcommand"], "invalid choice"),
    ],
)
def test_bad_input_gives_one_line(args: list[str], message: str) -> None:
    result = run_cli(*args)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert message in lines[0]
    assert "Traceback" not in result.stderr


def test_export_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", "--format", "txt", "--out", str(tmp_path), "--set", "N=1"]) == 0
    assert Path(capsys.readouterr().out.strip()).read_text().startswith("wheelhop symbolic model: N = 1")

"""Steppers come from a registry that other packages extend by entry point; the core never imports them."""
import ast
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

import torchsph
from torchsph import steppers
from torchsph.cli import validate
from torchsph.config import ConfigError
from torchsph.run import run

CALLS = []


class Recorder:
    """A stepper that records its calls (loaded through a fake entry point)."""

    @staticmethod
    def check_config(cfg):
        if cfg["t_end"] is not None and cfg["t_end"] > 1:
            raise ConfigError("t_end: the recorder stepper runs at most 1 s")

    @staticmethod
    def run(cfg, out_dir, interactive=None):
        CALLS.append((cfg["scene"]["name"], out_dir))
        return 0


RECORDER = Recorder()


@pytest.fixture
def with_recorder(monkeypatch):
    found = [EntryPoint("recorder", f"{__name__}:RECORDER", steppers.GROUP)]
    real = steppers.entry_points
    monkeypatch.setattr(steppers, "entry_points",
                        lambda group: found + list(real(group=group)) if group == steppers.GROUP else real(group=group))


def test_the_core_imports_nothing_from_surrogates():
    for path in Path(torchsph.__file__).parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not any(n.split(".")[0] == "surrogates" for n in names), path


def test_the_installed_surrogate_stepper_is_found_by_its_entry_point():
    assert steppers.names()[:1] == ["sph"] and "surrogate" in steppers.names()
    surrogate = steppers.get("surrogate")
    assert surrogate.__name__ == "surrogates.stepper" and callable(surrogate.run)


def test_a_registered_stepper_is_checked_then_runs(with_recorder, tmp_path):
    assert "recorder" in steppers.names()
    cfg = validate(["scene=couette", "stepper=recorder", "t_end=0.5"])
    CALLS.clear()
    assert run(cfg, tmp_path / "r") == 0 and CALLS == [("couette", tmp_path / "r")]
    with pytest.raises(ConfigError, match="at most 1 s"):
        validate(["scene=couette", "stepper=recorder", "t_end=2"])


def test_an_unknown_stepper_names_those_there_are(with_recorder, capsys, tmp_path):
    with pytest.raises(ConfigError, match="allowed: sph, recorder, surrogate"):
        validate(["stepper=gnn"])
    cfg = validate(["scene=couette"])
    cfg["stepper"] = "gnn"
    assert run(cfg, tmp_path / "r") == 2
    assert "entry-point group 'torchsph.steppers'" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()

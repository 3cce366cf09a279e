"""A non-editable install runs every command: the configs travel inside the package (torchsph/conf).

The wheel is built from this checkout and unpacked into a folder of its own; the commands run from an
unrelated working directory with only that folder on the path, so nothing is read from the checkout.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
COMMANDS = {"torchsph": "torchsph.cli", "torchsph-dataset": "surrogates.dataset",
            "torchsph-train": "surrogates.train", "torchsph-eval": "surrogates.evaluate"}


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("wheel")
    source = work / "source"  # a copy, so the build leaves nothing (build/, *.egg-info) in the checkout
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    for name in ("conf", "torchsph", "surrogates"):
        shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--quiet"]
    subprocess.run(pip + ["wheel", "--no-deps", "--no-build-isolation", "-w", str(work / "dist"), str(source)],
                   check=True, capture_output=True, cwd=work)
    wheel = next((work / "dist").glob("torchsph-*.whl"))
    target = work / "site"
    subprocess.run(pip + ["install", "--no-deps", "--target", str(target), str(wheel)], check=True,
                   capture_output=True, cwd=work)
    return target


def _run(installed: Path, module: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(installed))
    code = f"import sys, {module} as m; sys.exit(m.main(sys.argv[1:]) if m.main.__code__.co_argcount else m.main())"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, cwd=cwd,
                          timeout=300)


def test_the_install_holds_the_configs_and_is_what_runs(installed, tmp_path):
    assert (installed / "torchsph" / "conf" / "config.yaml").is_file()
    assert sorted(p.name for p in (installed / "torchsph" / "conf" / "scene").glob("*.yaml")) == \
        sorted(p.name for p in (ROOT / "conf" / "scene").glob("*.yaml"))
    env = dict(os.environ, PYTHONPATH=str(installed))
    where = subprocess.run([sys.executable, "-c", "import torchsph, surrogates; print(torchsph.__file__); "
                            "print(surrogates.__file__)"], capture_output=True, text=True, env=env, cwd=tmp_path,
                           check=True).stdout.split()
    assert all(Path(w).is_relative_to(installed) for w in where), where
    # the named materials travel with the configs (torchsph/conf/material)
    materials = subprocess.run([sys.executable, "-c", "from torchsph import materials; print(materials.MATERIAL_DIR); "
                                "print(materials.named('copper').conductivity)"], capture_output=True, text=True,
                               env=env, cwd=tmp_path, check=True).stdout.split()
    assert Path(materials[0]).is_relative_to(installed) and materials[1] == "401.0"


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_command_composes_its_config(installed, tmp_path, command):
    proc = _run(installed, COMMANDS[command], "--cfg", "job", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "MissingConfigException" not in proc.stderr


def test_the_installed_solver_runs_a_scene(installed, tmp_path):
    out = tmp_path / "run"
    proc = _run(installed, "torchsph.cli", "scene.dx=0.1", "t_end=0.03", "output.every=0.01", "output.quiet=true",
                f"output.dir={out}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (out / "trajectory.h5").is_file() and (out / "summary.json").is_file()

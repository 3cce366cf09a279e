"""Each scene's defaults are written once: conf/scene/NAME.yaml holds exactly its builder's defaults,
so `torchsph scene=NAME` and `make_scene(NAME)` build the same scene."""
import inspect
from pathlib import Path

import pytest
import yaml

from torchsph.scenes import SCENES

CONF = Path(__file__).resolve().parents[2] / "conf" / "scene"
SET_BY_THE_RUN = {"dtype", "device", "t_end", "dim"}


@pytest.mark.parametrize("path", sorted(CONF.glob("*.yaml")), ids=lambda p: p.stem)
def test_the_yaml_holds_the_builders_defaults(path):
    given = yaml.safe_load(path.read_text())
    assert given["name"] == path.stem and path.stem in SCENES
    defaults = {k: p.default for k, p in inspect.signature(SCENES[path.stem]).parameters.items()
                if k not in SET_BY_THE_RUN}
    assert {k: v for k, v in given.items() if k != "name"} == defaults


def test_every_scene_has_its_yaml():
    assert sorted(SCENES) == sorted(p.stem for p in CONF.glob("*.yaml"))

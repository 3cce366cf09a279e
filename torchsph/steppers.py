"""Steppers: what advances a run of the command line (`stepper=NAME`).

A stepper is an object (a module will do) with
    check_config(cfg)                     raise config.ConfigError for its own settings, before anything runs;
    run(cfg, out_dir, interactive=None)   the whole run into out_dir, returning the exit code.
The SPH step is built in (`sph`, torchsph.run). Other packages add steppers under the entry-point group
`torchsph.steppers` (surrogates adds `surrogate`: a trained model in place of the step), so this package
never imports them; they build on the public run API of torchsph.run (build, RunFiles, summarise, ...).
"""
from __future__ import annotations

from importlib.metadata import entry_points

from .config import ConfigError

GROUP = "torchsph.steppers"
BUILT_IN = "sph"


def names() -> list[str]:
    """Every stepper that can be named: the built-in one, then those of installed packages."""
    return [BUILT_IN] + sorted({ep.name for ep in entry_points(group=GROUP)} - {BUILT_IN})


def get(name: str):
    """The stepper called `name` (loaded on first use); ConfigError naming the ones there are."""
    if name == BUILT_IN:
        from . import run
        return run.SPH_STEPPER
    found = [ep for ep in entry_points(group=GROUP) if ep.name == name]
    if not found:
        raise ConfigError(f"stepper={name!r}: allowed: {', '.join(names())} (a package adds one under the "
                          f"entry-point group {GROUP!r})")
    try:
        return found[0].load()
    except ImportError as err:
        raise ConfigError(f"stepper={name}: its package cannot be imported ({err}); reinstall it") from None

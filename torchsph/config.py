"""Checks of a resolved run config (a nested dict, as Hydra composes it from conf/).

Every check names the key and what is allowed, in one line, before anything runs.
"""
from __future__ import annotations

import inspect
import math
from numbers import Number
from pathlib import Path

import torch

from .corrections import OPERATORS
from .kernels import KERNELS, get_kernel
from .scenes import SCENES
from .schemes import EFFECTS, FLUID_CONSTANTS, SCHEMES, SET_BY_THE_SOLVER, Physics

DTYPES = {"float32": torch.float32, "float64": torch.float64}
NOT_SCENE_PARAMS = {"dim", "dtype", "device", "t_end"}  # set by the run (t_end is top level)


class ConfigError(ValueError):
    """A bad config value; the message names the key and what is allowed."""


def _positive(cfg: dict, key: str, value, allow_none: bool = False, allow_zero: bool = False) -> None:
    if value is None and allow_none:
        return
    ok = _number(value) and math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        what = "a finite number >= 0" if allow_zero else "a finite positive number"
        raise ConfigError(f"{key}={value!r}: must be {what}" + (" or null" if allow_none else ""))


def _number(value) -> bool:
    return isinstance(value, Number) and not isinstance(value, bool)


def _boolean(key: str, value) -> None:
    if not isinstance(value, bool):
        raise ConfigError(f"{key}={value!r}: must be true or false")


def _integer(key: str, value, least: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool) or value < least:
        raise ConfigError(f"{key}={value!r}: must be an integer >= {least}")


# scene parameters that may be zero (a jitter, no gravity, a plate at rest, no background pressure)
SCENE_ZERO_ALLOWED = {"jitter", "g", "speed", "force", "background_pressure", "poisson_ratio", "tip_speed",
                      "hardening_modulus", "hugoniot_slope", "gruneisen", "noise"}
SCENE_INTEGERS = {"wall_layers": 1, "relax_seed": 0, "clamp_layers": 1, "seed": 0}
SCENE_BOOLEANS = {"stress_points"}
SCENE_SIGNED = {"strain"}  # any finite number (bar_tension's stretch: negative is compression)
# scheme coefficients: name -> (may be null, may be zero); the others of schemes.Physics are names
SCHEME_NUMBERS = {"nu": (False, True), "gamma": (False, False), "background_pressure": (False, True),
                  "alpha": (False, True), "delta": (False, True), "alpha_delta": (False, True),
                  "shift_cfl": (False, False), "riemann_eta": (True, False), "sigma": (False, True),
                  "transport_pressure": (True, False), "rho0": (False, False), "c0": (True, False),
                  "solid_alpha": (True, True), "stress_epsilon": (False, True), "stress_exponent": (False, False), "xsph_epsilon": (False, True),
                  "smoothing_alpha": (False, True), "hourglass_alpha": (True, True),
                  "contact_stiffness": (False, False)}
# scheme coefficients whose null means the scene's own value (Scene.physics), else schemes.Physics's default
SCENE_DEFAULTED = {"solid_alpha", "hourglass_alpha"}
# the kernel support over dx (support = factor * h_over_dx dx) that a run may use: fewer than about
# 1.5 dx leaves a particle without neighbours, more than 12 dx costs hundreds of pairs per particle
SUPPORT_OVER_DX = (1.5, 12.0)
CFL_MAX = {"cfl_acoustic": 1.0, "cfl_force": 1.0, "cfl_viscous": 0.5}  # leapfrog stability limits


def _scene_values(scene: dict) -> None:
    for key, value in scene.items():
        if key == "name" or value is None:
            continue
        if key in SCENE_INTEGERS:
            _integer(f"scene.{key}", value, SCENE_INTEGERS[key])
        elif key in SCENE_BOOLEANS:
            _boolean(f"scene.{key}", value)
        elif key in SCENE_SIGNED:
            if not (_number(value) and math.isfinite(value)):
                raise ConfigError(f"scene.{key}={value!r}: must be a finite number")
        elif _number(value) or isinstance(value, bool):
            _positive({}, f"scene.{key}", value, allow_zero=key in SCENE_ZERO_ALLOWED)


def _scheme_values(scheme: dict) -> None:
    for key, value in scheme.items():
        if key in SCHEME_NUMBERS:
            nullable, zero = SCHEME_NUMBERS[key]
            _positive({}, f"scheme.{key}", value, allow_none=nullable, allow_zero=zero)
        elif key == "riemann_iterations":
            _integer(f"scheme.{key}", value, 1)


def scene_parameters(name: str) -> list[str]:
    """The keyword parameters a scene builder accepts (what scene.* may set)."""
    params = inspect.signature(SCENES[name]).parameters
    return sorted(k for k, p in params.items() if p.default is not p.empty and k not in NOT_SCENE_PARAMS)


def check_device(device: str) -> None:
    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError):
        raise ConfigError(f"device={device}: not a device name; allowed: cpu, cuda, cuda:N") from None
    if dev.type == "cuda":
        if not torch.cuda.is_available():
            raise ConfigError(f"device={device}: no CUDA device is available on this machine "
                              f"(torch.cuda.is_available() is False); allowed here: cpu")
        if dev.index is not None and dev.index >= torch.cuda.device_count():
            raise ConfigError(f"device={device}: this machine has {torch.cuda.device_count()} CUDA device(s); "
                              f"allowed: cuda:0 to cuda:{torch.cuda.device_count() - 1}")
    elif dev.type != "cpu":
        raise ConfigError(f"device={device}: unsupported device type; allowed: cpu, cuda, cuda:N")


KNOWN = {"": {"t_end", "device", "dtype", "seed", "restart", "compile", "scene", "scheme", "kernel", "integrator",
              "output", "stepper", "surrogate", "operator", "effects"},
         "kernel": {"name", "h_over_dx"},
         "integrator": {"name", "cfl_acoustic", "cfl_force", "cfl_viscous", "skin", "check_every", "dt"},
         "surrogate": {"checkpoint"},
         "output": {"dir", "every", "checkpoint_every", "quiet", "vtk", "plots", "probes", "probe_fields"}}


def _known_keys(cfg: dict) -> None:
    for section, known in KNOWN.items():
        node = (cfg.get(section) or {}) if section else cfg
        unknown = sorted(set(node) - known)
        if unknown:
            key = f"{section}.{unknown[0]}" if section else unknown[0]
            raise ConfigError(f"{key}: not a torchsph setting; allowed{' under ' + section if section else ''}: "
                              f"{', '.join(sorted(known))}")


def check_writable(folder, key: str) -> None:
    """Create `folder` (and its parents) and a file in it, so that a read-only disk, a missing permission
    or a file in the way stops the command in one line before it runs; the test file is removed."""
    folder = Path(str(folder))
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".torchsph-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise ConfigError(f"{key}={folder}: cannot be written ({err.strerror or err}); choose a folder you can "
                          f"write to") from None


def check_probes(probes: dict, dim: int, lo, hi) -> None:
    """Each probe (name -> point) has the scene's dimension and lies in its domain [lo, hi]."""
    for name, point in probes.items():
        if len(point) != dim:
            raise ConfigError(f"output.probes.{name}={list(point)}: the scene is {dim}-D, so a probe "
                              f"needs {dim} coordinates")
        if not all(a <= c <= b for c, a, b in zip(point, lo, hi)):
            box = " x ".join(f"[{a:.4g}, {b:.4g}]" for a, b in zip(lo, hi))
            raise ConfigError(f"output.probes.{name}={list(point)}: outside the scene's domain {box}")


def check(cfg: dict) -> None:
    """Raise ConfigError on the first bad value of a resolved run config."""
    _known_keys(cfg)
    if cfg["integrator"].get("name") != "kick_drift_kick":
        raise ConfigError(f"integrator.name={cfg['integrator'].get('name')!r}: allowed: kick_drift_kick")
    scene = cfg["scene"]
    if scene.get("name") not in SCENES:
        raise ConfigError(f"scene.name={scene.get('name')!r}: no such scene; available: {', '.join(sorted(SCENES))}")
    allowed = scene_parameters(scene["name"])
    unknown = sorted(set(scene) - set(allowed) - {"name"})
    if unknown:
        raise ConfigError(f"scene.{unknown[0]}: not a parameter of scene {scene['name']}; allowed: {', '.join(allowed)}")
    _positive(cfg, "scene.dx", scene.get("dx"))
    _scene_values(scene)
    _positive(cfg, "t_end", cfg.get("t_end"), allow_none=True)
    if cfg["scheme"].get("name") not in SCHEMES:
        raise ConfigError(f"scheme={cfg['scheme'].get('name')!r}: no such scheme; available: {', '.join(sorted(SCHEMES))}")
    # a scheme's coefficients are effect options; it may also replace a constant of the scene's fluid
    # (transport_velocity drops the equation of state's background pressure)
    options = set(Physics.__dataclass_fields__) - SET_BY_THE_SOLVER
    coefficients = sorted(set(cfg["scheme"]) - {"name"} - options - FLUID_CONSTANTS)
    if coefficients:
        raise ConfigError(f"scheme.{coefficients[0]}: not a scheme coefficient; allowed: {', '.join(sorted(options))} "
                          f"and the fluid's constants {', '.join(sorted(FLUID_CONSTANTS))}")
    _scheme_values(cfg["scheme"])
    kernel = cfg["kernel"]
    if kernel.get("name") not in KERNELS:
        raise ConfigError(f"kernel={kernel.get('name')!r}: no such kernel; available: {', '.join(KERNELS)}")
    _positive(cfg, "kernel.h_over_dx", kernel.get("h_over_dx"))
    factor = get_kernel(kernel["name"], 1).support(1.0)
    lo, hi = SUPPORT_OVER_DX
    if not lo <= factor * kernel["h_over_dx"] <= hi:
        raise ConfigError(f"kernel.h_over_dx={kernel['h_over_dx']!r}: the {kernel['name']} kernel's support "
                          f"{factor:g} h must lie between {lo:g} and {hi:g} dx, so h_over_dx between "
                          f"{lo / factor:.3g} and {hi / factor:.3g}")
    integ = cfg["integrator"]
    for key, most in CFL_MAX.items():
        _positive(cfg, f"integrator.{key}", integ.get(key))
        if integ[key] > most:
            raise ConfigError(f"integrator.{key}={integ[key]!r}: above {most:g}, the leapfrog's stability limit")
    _positive(cfg, "integrator.skin", integ.get("skin"), allow_zero=True)
    if not isinstance(integ.get("check_every"), int) or integ["check_every"] < 1:
        raise ConfigError(f"integrator.check_every={integ.get('check_every')!r}: must be an integer >= 1")
    _positive(cfg, "integrator.dt", integ.get("dt"), allow_none=True)
    effects = cfg.get("effects") or []
    if not isinstance(effects, (list, tuple)) or any(e not in EFFECTS for e in effects):
        raise ConfigError(f"effects={effects!r}: must be a list of effect names; allowed: {', '.join(sorted(EFFECTS))}")
    from .steppers import get as get_stepper  # steppers imports this module
    get_stepper(str(cfg.get("stepper", "sph"))).check_config(cfg)  # unknown: names the installed ones
    if cfg.get("operator", "sph") not in OPERATORS:
        raise ConfigError(f"operator={cfg.get('operator')}: no such operator; available: {', '.join(OPERATORS)}")
    if cfg.get("dtype") not in DTYPES:
        raise ConfigError(f"dtype={cfg.get('dtype')!r}: allowed: {', '.join(DTYPES)}")
    check_device(str(cfg.get("device")))
    if not isinstance(cfg.get("seed"), int) or isinstance(cfg.get("seed"), bool):
        raise ConfigError(f"seed={cfg.get('seed')!r}: must be an integer")
    _boolean("compile", cfg.get("compile", False))
    out = cfg["output"]
    for key in ("quiet", "vtk", "plots"):
        _boolean(f"output.{key}", out.get(key, False))
    _positive(cfg, "output.every", out.get("every"), allow_none=True)
    _positive(cfg, "output.checkpoint_every", out.get("checkpoint_every"), allow_none=True)
    if not isinstance(out.get("probes") or {}, dict):
        raise ConfigError(f"output.probes={out['probes']!r}: give named points, e.g. output.probes={{p1:[3.9,0.2]}}")
    for name, point in (out.get("probes") or {}).items():
        if not (isinstance(point, (list, tuple)) and point and all(_number(c) for c in point)):
            raise ConfigError(f"output.probes.{name}={point!r}: a probe is a list of coordinates, e.g. [3.9, 0.2]")
        if not all(math.isfinite(c) for c in point):
            raise ConfigError(f"output.probes.{name}={list(point)}: coordinates must be finite numbers")
    if out.get("probes"):  # their dimension and domain, against the scene this variant builds
        params = {k: v for k, v in scene.items() if k != "name" and v is not None}
        try:
            built = SCENES[scene["name"]](dtype=torch.float32, device="cpu", **params)
        except ValueError as err:
            raise ConfigError(f"scene {scene['name']} (scene.dx={scene.get('dx')}): {err}") from None
        check_probes(out["probes"], built.dim, built.box_lo, built.box_hi)
    fields = out.get("probe_fields")
    if not (isinstance(fields, (list, tuple)) and fields and all(isinstance(f, str) for f in fields)):
        raise ConfigError(f"output.probe_fields={fields!r}: give a non-empty list of field names, "
                          f"e.g. output.probe_fields=[p,v]")
    if cfg.get("restart") is not None and not Path(str(cfg["restart"])).exists():
        raise ConfigError(f"restart={cfg['restart']}: no such file or folder (give a checkpoint file or a run folder)")

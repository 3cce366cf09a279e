"""The `torchsph` command (and `python -m torchsph`): a Hydra app over conf/.

    torchsph                                         # the default scene, dam_break_2d
    torchsph scene=hydrostatic_tank scene.dx=0.02 t_end=1 scheme=wcsph kernel=cubic
    torchsph --multirun scene.dx=0.05,0.04 kernel=wendland,quintic [hydra/launcher=joblib]

Overrides are checked before Hydra starts (an unknown key, a missing config option, a bad value or
an absent device stops with one line naming the key and what is allowed), so a sweep never starts
half its runs. Exit codes: 0 success, 2 bad config, 3 unstable run (1: any other error).
"""
from __future__ import annotations

import datetime
import json
import sys
from pathlib import Path

# an installed copy carries conf/ inside the package (pyproject.toml); a source checkout has it beside
CONF_DIR = next(d for d in (Path(__file__).resolve().parent / "conf", Path(__file__).resolve().parent.parent / "conf")
                if d.is_dir())
GROUPS = ("scene", "scheme", "kernel", "integrator", "output")
# Hydra flags that take a value (the value is not an override)
FLAGS_WITH_VALUE = {"--config-name", "-cn", "--config-path", "-cp", "--config-dir", "-cd",
                    "--experimental-rerun", "--package", "-p"}
FLAGS_WITHOUT_RUN = {"--help", "-h", "--hydra-help", "--version", "--cfg", "-c", "--info", "-i",
                     "--shell-completion", "-sc", "--resolve"}
_single_run_code: list[int] = []


def _task(cfg) -> int:
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import OmegaConf

    from .run import run
    out_dir = Path(HydraConfig.get().runtime.output_dir)
    code = run(OmegaConf.to_container(cfg, resolve=True), out_dir)
    _single_run_code.append(code)
    return code


def _options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))


def _split(argv: list[str]) -> tuple[list[str], bool, bool]:
    """(overrides, multirun, runs_at_all) from the command line."""
    overrides, multirun, runs, skip = [], False, True, False
    for arg in argv:
        if skip:
            skip = False
        elif arg in ("--multirun", "-m"):
            multirun = True
        elif arg in FLAGS_WITH_VALUE:
            skip = True
        elif arg.split("=")[0] in FLAGS_WITH_VALUE or arg in FLAGS_WITHOUT_RUN:
            runs = runs and arg not in FLAGS_WITHOUT_RUN
        elif not arg.startswith("-"):
            overrides.append(arg)
    return overrides, multirun, runs


def _variants(overrides: list[str]) -> list[list[str]]:
    """Override lists to check: every sweep's first values together, then each other value in turn."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.core.override_parser.types import OverrideType

    parsed = OverridesParser.create().parse_overrides(overrides)
    prefix = {OverrideType.ADD: "+", OverrideType.FORCE_ADD: "++", OverrideType.DEL: "~"}
    choices = []
    for o in parsed:
        key = prefix.get(o.type, "") + o.get_key_element()
        if o.is_sweep_override():
            try:
                values = list(o.sweep_string_iterator())
            except Exception:  # interval sweeps (for optimiser sweepers) have no finite list
                values = [None]
            choices.append([f"{key}={v}" if v is not None else None for v in values])
        else:
            choices.append([o.input_line])
    base = [c[0] for c in choices]
    out = [base]
    for n, c in enumerate(choices):
        out += [base[:n] + [v] + base[n + 1:] for v in c[1:]]
    return [[o for o in v if o is not None] for v in out]


def _check_keys(cfg, overrides: list[str]) -> None:
    """Unknown keys and missing options, named in one line (Hydra's own messages span several)."""
    from omegaconf import OmegaConf

    from .config import ConfigError
    for line in overrides:
        key, _, value = line.partition("=")
        if key.startswith(("+", "~")) or key.startswith("hydra"):
            continue
        if key in GROUPS:
            if value not in _options(key):
                raise ConfigError(f"{key}={value}: no such {key}; available: {', '.join(_options(key))}")
            continue
        parent, _, leaf = key.rpartition(".")
        node = OmegaConf.select(cfg, parent) if parent else cfg
        if node is None or not OmegaConf.is_dict(node) or leaf not in node:
            where = f"under '{parent}'" if parent else "at the top level"
            known = ", ".join(sorted(str(k) for k in node.keys())) if OmegaConf.is_dict(node) else "none"
            raise ConfigError(f"{key}: unknown config key; keys {where}: {known} "
                              f"(a new key needs +{key}=...)")


def validate(overrides: list[str]) -> dict:
    """Compose every variant of the overrides and check it; returns the first resolved config.
    Raises ConfigError with a one-line message."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from .config import ConfigError, check
    first = None
    try:
        variants = _variants(overrides)
    except Exception as err:  # Hydra's OverrideParseException, e.g. 'scene.dx=[1' or an unquoted {a:[1,2]}
        lines = [line for line in str(err).strip().splitlines() if line.strip()]
        raise ConfigError(f"cannot parse the overrides: {lines[0] if lines else err}; quote values with brackets "
                          f"or braces for the shell, e.g. 'output.probes={{P:[1.0,0.2]}}'") from None
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None, job_name="torchsph"):
        for variant in variants:
            groups_only = [o for o in variant if o.partition("=")[0] in GROUPS
                           and o.partition("=")[2] in _options(o.partition("=")[0])]
            _check_keys(compose(config_name="config", overrides=groups_only), variant)
            try:
                cfg = compose(config_name="config", overrides=variant)
                resolved = OmegaConf.to_container(cfg, resolve=True)
            except Exception as err:  # Hydra and OmegaConf composition errors
                raise ConfigError(str(err).strip().splitlines()[0]) from None
            check(resolved)
            first = first or resolved
    return first


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    overrides, multirun, runs = _split(argv)
    if runs:
        from .config import ConfigError, check_writable
        try:
            resolved = validate(overrides)
        except ConfigError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        if not any(o.startswith("output.dir=") for o in overrides):
            # pin the folder that ${now:...} named, so the sweep's runs can be found afterwards
            argv.append(f"output.dir={resolved['output']['dir']}")
        # a sweep's folder is hydra.sweep.dir when given, else output.dir (conf/config.yaml)
        sweep_dir = next((o.partition("=")[2] for o in overrides if o.startswith("hydra.sweep.dir=")),
                         resolved["output"]["dir"])
        target = Path(sweep_dir if multirun else resolved["output"]["dir"])
        if target.exists() and (not target.is_dir() or any(target.iterdir())):
            # refused here, before Hydra writes its .hydra/ files into the folder
            what = "is a file" if not target.is_dir() else "already exists and is not empty"
            key = "hydra.sweep.dir" if multirun and sweep_dir != resolved["output"]["dir"] else "output.dir"
            print(f"error: {key}={target} {what}; nothing there was changed. Choose a new folder"
                  + ("" if multirun else f", or restart={target} to continue that run into a new one"),
                  file=sys.stderr)
            return 2
        try:
            check_writable(target, "hydra.sweep.dir" if multirun and sweep_dir != resolved["output"]["dir"]
                           else "output.dir")
        except ConfigError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
    import hydra

    app = hydra.main(config_path=str(CONF_DIR), config_name="config", version_base=None)(_task)
    sys.argv = [sys.argv[0] if sys.argv else "torchsph"] + argv
    _single_run_code.clear()
    app()
    if not runs:
        return 0
    if not multirun:
        return _single_run_code[-1] if _single_run_code else 1
    return _sweep_code(target)


def _sweep_code(sweep_dir: Path) -> int:
    """The worst exit code of a sweep's runs (each run leaves summary.json; a run without one crashed)."""
    codes = []
    for run_dir in sorted(p for p in sweep_dir.iterdir() if p.is_dir() and not p.name.startswith(".")):
        summary = run_dir / "summary.json"
        codes.append(json.loads(summary.read_text())["exit_code"] if summary.exists() else 1)
    print(f"sweep of {len(codes)} runs in {sweep_dir} finished {datetime.datetime.now():%H:%M:%S}: "
          f"{sum(c == 0 for c in codes)} ok, {sum(c != 0 for c in codes)} failed")
    return max(codes, default=1)

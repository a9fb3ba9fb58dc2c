"""``afstik batch``: many runs in one call (sweeps); per-run metrics and status.

    afstik batch --config sweep.json --out runs/sweep
    afstik batch --set duration=10 --grid method=cik;rrbsi-afstik \
                 --runs 100 --uniform q0=-0.1,2.7:0.1,3.0 --out runs/sweep
    afstik batch --robot ur5 --set task=pose --grid kp=100;400 --out runs/ur5
    afstik batch --robot panda --plant mujoco --grid payload=0;1 --out runs/payload
    afstik batch --inverse qp --set qdd_max=20 --out runs/qp
"""

from __future__ import annotations

import argparse
from pathlib import Path

from afstik.cli import options as opt
from afstik.cli.common import EXIT_INTERRUPTED
from afstik.errors import InputError
from afstik.parsing import parse_number, parse_vector

__all__ = ["NAME", "add_parser", "cmd", "batch_config"]

NAME = "batch"


def add_parser(sub) -> argparse.ArgumentParser:
    """Add ``afstik batch`` to the subparsers ``sub``."""
    b = sub.add_parser(
        NAME,
        help="many runs in one call (sweeps); per-run metrics and status",
        description=(
            "Simulate a sweep of scenarios. --config reads a JSON sweep (keys base, grid, "
            "random, runs; see afstik.studies.batch); the flags add to it: --set KEY=VALUE sets a "
            "base field, --grid KEY=V1;V2;... sweeps a field, --runs N with --uniform "
            "KEY=LOW:HIGH draws N uniform samples per grid point (vectors as 0,0.9*pi). "
            "Writes summary.json, runs.json and runs.csv; exit code 0 even if some runs "
            "diverged (the summary counts each status). Runs go out in chunks (files in "
            "OUT/chunks): in this process, on a local Dask cluster (--workers N) or on a "
            "Dask scheduler (--scheduler ADDRESS), with the same runs.csv everywhere; the "
            "same command run again into the same folder reuses the finished chunks."
        ),
    )
    b.add_argument("--config", help="JSON sweep file")
    b.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    b.add_argument("--grid", action="append", default=[], metavar="KEY=V1;V2")
    b.add_argument("--uniform", action="append", default=[], metavar="KEY=LOW:HIGH")
    b.add_argument("--runs", help="random samples per grid point (with --uniform)")
    b.add_argument("--seed", default="0", help="seed of the random samples (default 0)")
    b.add_argument("--timeseries", action="store_true", help="also write every run's time series")
    g = b.add_argument_group(
        "run fields", "set the base field of every run (as --set KEY=VALUE; --set wins)"
    )
    for flag, what in _FIELD_FLAGS.items():
        g.add_argument(flag, help=what)
    opt.add_backend(b)
    opt.add_out(b)
    opt.add_actuator_flags(b)
    opt.add_cluster(b)
    opt.add_report_flags(b)
    return b


#: Flags that set one base field of the sweep -> their help.
_FIELD_FLAGS = {
    "--robot": "planar2 (default), planar3, panda, ur5 or the path of a .urdf file",
    "--plant": "kinematic (default) or mujoco (readable loop; payload, payload_com, "
    "friction_scale, torque_noise, torque_limits as fields)",
    "--inverse": "dls (default), exact or qp (the constrained step)",
}


def _batch_value(field: str, text: str):
    """A flag value: JSON if it parses (numbers, lists, strings), else numbers with pi."""
    import json

    text = text.strip()
    try:
        return json.loads(text)
    except ValueError:
        pass
    if any(ch.isdigit() for ch in text) or "pi" in text:
        try:
            v = parse_vector(field, text)
            return float(v[0]) if v.size == 1 and "," not in text else v.tolist()
        except InputError:
            pass
    return text


def _key_value(flag: str, item: str) -> tuple[str, str]:
    key, sep, value = item.partition("=")
    if not sep or not key.strip():
        raise InputError(flag, item, "KEY=VALUE")
    return key.strip(), value


def batch_config(a) -> dict:
    """The sweep description from ``--config`` and the flags (flags win)."""
    import json

    config: dict = {}
    if a.config:
        try:
            config = json.loads(Path(a.config).read_text(encoding="utf-8"))
        except OSError as exc:
            raise InputError("--config", a.config, f"a readable file ({exc.strerror})") from None
        except ValueError as exc:
            raise InputError("--config", a.config, f"valid JSON ({exc})") from None
        if not isinstance(config, dict):
            raise InputError("--config", a.config, "a JSON object")
    base = dict(config.get("base", {}))
    # the "actuators" flags set base fields (as --set qdd_max=...; --set comes after them)
    for key, value in opt.actuator_fields(a).items():
        flag = getattr(a, key, None)
        if flag is not None:
            base[key] = list(value) if isinstance(value, tuple) else value
    for flag in _FIELD_FLAGS:
        value = getattr(a, flag[2:], None)
        if value is not None:
            base[flag[2:]] = value.strip()
    for item in a.set:
        k, v = _key_value("--set", item)
        base[k] = _batch_value(f"--set {k}", v)
    if base:
        config["base"] = base
    grid = dict(config.get("grid", {}))
    for item in a.grid:
        k, v = _key_value("--grid", item)
        grid[k] = [_batch_value(f"--grid {k}", p) for p in v.split(";")]
    if grid:
        config["grid"] = grid
    if a.uniform or a.runs:
        rnd = dict(config.get("random", {}))
        uni = dict(rnd.get("uniform", {}))
        for item in a.uniform:
            k, v = _key_value("--uniform", item)
            lo, sep, hi = v.partition(":")
            if not sep:
                raise InputError("--uniform", item, "KEY=LOW:HIGH, e.g. q0=-0.1,2.7:0.1,3.0")
            uni[k] = [_batch_value(f"--uniform {k}", lo), _batch_value(f"--uniform {k}", hi)]
        rnd["uniform"] = uni
        if a.runs:
            runs = parse_number("--runs", a.runs)
            if runs != int(runs) or runs < 1:
                raise InputError("--runs", a.runs, "a whole number >= 1")
            rnd["runs"] = int(runs)
        seed = parse_number("--seed", a.seed)
        if seed != int(seed):
            raise InputError("--seed", a.seed, "an integer")
        rnd["seed"] = int(seed)
        config["random"] = rnd
    return config


def cmd(a) -> int:
    """Run ``afstik batch``; returns the exit code."""
    import sys

    from afstik.cli.report import require_report_extra, write_if_asked
    from afstik.progress import Progress
    from afstik.studies.batch import expand, run_batch, write_batch

    backend = opt.backend(a)
    config = batch_config(a)
    size = opt.chunk_size(a)
    distributed = a.scheduler is not None or a.workers is not None
    if a.timeseries and (distributed or size is not None):
        raise InputError(
            "--timeseries", "with --scheduler/--workers/--chunk-size", "in-process only"
        )
    scenarios = expand(config)
    if a.report:
        require_report_extra()
    out = opt.check_out_dir("--out", a.out)
    engine = opt.cluster_engine(a)
    bar = Progress(len(scenarios), desc="batch", quiet=a.quiet, lines=False)
    if a.timeseries:
        with bar:
            res = run_batch(scenarios, timeseries=True, backend=backend, bar=bar)
    else:
        say = None if a.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
        if bar.drawing:  # the bar shows the chunks; their text lines would only repeat it
            say = None
        with engine as eng, bar:
            try:
                res = run_batch(
                    scenarios,
                    backend=backend,
                    client=eng.client,
                    checkpoint=out,
                    chunk_size=size,
                    progress=say,
                    bar=bar,
                )
            except KeyboardInterrupt:
                done = len(list((out / "chunks").glob("chunk-*")))
                print(
                    f"afstik: interrupted; {done} finished chunk files are in {out / 'chunks'}; "
                    "run the same command again to resume from them",
                    file=sys.stderr,
                )
                return EXIT_INTERRUPTED
    write_batch(res, out, config=config)
    counts = ", ".join(f"{v} {k}" for k, v in sorted(res.counts.items()))
    reuse = ""
    if res.chunks is not None:
        c = res.chunks
        reuse = f"; {c['chunks']} chunks ({c['reused']} reused, {c['computed']} computed)"
    print(
        f"{len(res.runs)} runs ({counts}) in {res.elapsed_s:.2f} s, "
        f"{res.steps_per_s:.3g} robot-steps/s{reuse}; results in {out}"
    )
    return write_if_asked(a, out)

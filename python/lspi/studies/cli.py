"""The ``lspi`` command: ``lspi study NAME [options]``, ``lspi plot DIR``, ``lspi preset NAME``.

Also ``python -m lspi ...``. Exit status: 0 done, 1 some runs failed (the finished ones are
stored; the same command again retries the rest), 2 bad options or configuration, 130 interrupted.
"""

from __future__ import annotations

import argparse
import logging
import os
import re
import sys
import time
from typing import Any, Callable, List, Optional, Sequence

from .config import STUDIES

__all__ = ["main", "build_parser"]

_EPILOG = """\
studies:
  pendulum        Table 5: OLSPI, OKLSPI, AOLSPI with/without extrapolation, Babel (Fig. 4, 5, 6)
  car-on-hill     Table 4: OKLSPI on the car on the hill (Fig. 3)
  sparsification  ALD against coherence: |D| and execution time (Fig. 2)
  trust-radius    AOLSPI with p_e in {0.1, 0.5, 0.9} (Fig. 7)
  extrapolation   leave-one-out check of the extrapolation (31)-(32) (Fig. 8)
  running-plant   the pendulum learnt on one trajectory, never reset
  widths          hand-set kernel widths against the automatic population
  cart-pole       AOLSPI balancing the PILCO cart-pole, next to the LQR (docs/cart_pole.md)
  arm             vector-action AOLSPI on the two-link arm, next to the parallel instances (docs/two_link_arm.md)
  batch           LSPI and KLSPI from logged data, with and without policy selection, beside the online agents

examples:
  lspi study pendulum --out results/pendulum          # small default, about a minute on 2 cores
  lspi study pendulum --full --out results/pendulum-full --workers 8
  lspi study car-on-hill --scheduler tcp://127.0.0.1:8786
  lspi preset pendulum > my.toml   # edit, then: lspi study pendulum --config my.toml --out results/mine
  lspi plot results/pendulum
"""


def _integer_at_least(minimum: int, expected: str) -> Callable[[str], int]:
    """An argparse type: an integer >= minimum, with `expected` in the error message."""

    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = minimum - 1
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
        return value

    return convert


_positive_int = _integer_at_least(1, "a positive integer")
_seed = _integer_at_least(0, "a non-negative integer")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``lspi`` command."""
    parser = argparse.ArgumentParser(
        prog="lspi", description="Reproduce the studies of section 4 of 'Least-squares policy iteration "
        "algorithms for robotics: Online, continuous, and automatic'.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"lspi {_lspi_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    study = sub.add_parser("study", help="run (or finish) a study", epilog=_EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    study.add_argument("name", metavar="NAME", help=f"one of: {', '.join(STUDIES)}, running-plant, widths, cart-pole, arm, batch")
    study.add_argument("--runs", type=_positive_int, help="independent runs per variant (preset: a few; --full: 90)")
    study.add_argument("--trials", type=_positive_int, help="trials per run (overrides the preset)")
    study.add_argument("--seed", type=_seed, help="base seed; run k uses a seed derived from it and k (default 1)")
    study.add_argument("--out", metavar="DIR", help="output folder (default results/NAME); finished runs there "
                       "are reused")
    study.add_argument("--workers", type=_positive_int, help="local processes (default: all cores; 1: in this "
                       "process)")
    study.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask distributed cluster, e.g. "
                       "tcp://127.0.0.1:8786")
    study.add_argument("--config", metavar="FILE", help="TOML file merged into the shipped preset "
                       "(see `lspi preset NAME`)")
    study.add_argument("--full", action="store_true", help="the paper's size (e.g. 90 runs x 300 trials)")
    study.add_argument("--backend", choices=("native", "fmpy"), help="plant host (default native; falls back to "
                       "fmpy with a warning)")
    study.add_argument("--overwrite", action="store_true", help="recompute stored runs made with another "
                       "configuration instead of refusing")
    study.add_argument("--no-progress", action="store_true", help="no progress bars")
    study.add_argument("--no-figures", action="store_true", help="skip drawing the figures")
    study.add_argument("-q", "--quiet", action="store_true", help="only warnings and the summary")
    study.add_argument("--swingup", action="store_true", help="cart-pole only: also score the energy swing-up "
                       "(with the LQR) on the swing-up task")

    plot = sub.add_parser("plot", help="redraw the figures of a saved study")
    plot.add_argument("dir", metavar="DIR", help="a study's output folder")

    export = sub.add_parser("export-c", help="write an agent's greedy policy as dependency-free C99 (NAME.c, NAME.h)")
    export.add_argument("agent", metavar="AGENT", help="an agent file (agent.save) or a population file")
    export.add_argument("dir", metavar="DIR", help="output folder (created if needed)")
    export.add_argument("--name", default="lspi_policy", help="C identifier of the files and functions")
    export.add_argument("--exp", choices=("libm", "inline", "libmvec"), default="libm",
                        help="the kernel's exp: the C library's (default), one in the source that compilers "
                             "vectorise, or the C library's vector exp (glibc's libmvec); agreement to rounding")

    fmu = sub.add_parser("export-fmu", help="write an agent's greedy policy as an FMI 2.0 co-simulation controller FMU")
    fmu.add_argument("agent", metavar="AGENT", help="an agent file (agent.save) or a population file")
    fmu.add_argument("fmu", metavar="FMU", help="the .fmu file to write")
    fmu.add_argument("--name", default="lspi_controller", help="model identifier (a C identifier)")
    fmu.add_argument("--inputs", help="comma-separated names of the state inputs, in the agent's order "
                     "(default x0,x1,...)")
    fmu.add_argument("--output", default="u", help="name of the action output (default u)")
    fmu.add_argument("--value", default="q", help="name of the output Q(s, u) of the action (default q)")
    fmu.add_argument("--step-size", type=float, help="the plant's sampling period in seconds (DefaultExperiment)")

    preset = sub.add_parser("preset", help="print a study's shipped preset (a starting point for --config)")
    preset.add_argument("name", metavar="NAME", help=f"one of: {', '.join(STUDIES)}")
    return parser


def _lspi_version() -> str:
    from .. import __version__

    return __version__


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``lspi`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING if getattr(args, "quiet", False) else logging.INFO,
                        format="%(levelname)s: %(message)s")
    from . import ResumeError, StudyError, plot, preset_text, run_study

    scheduler = getattr(args, "scheduler", None)
    if scheduler is not None and not re.fullmatch(r"(tcp|tls|inproc|ucx)://[^\s:/]+(:\d+)?", scheduler):
        print(f"lspi: error: --scheduler: expected an address like tcp://HOST:PORT, got {scheduler!r}", file=sys.stderr)
        return 2
    try:
        if args.command == "preset":
            sys.stdout.write(preset_text(args.name))
            return 0
        if args.command == "export-c":
            return _export_c(args)
        if args.command == "export-fmu":
            return _export_fmu(args)
        if args.command == "plot":
            files = plot(args.dir)
            _print_files(files)
            return 0
        if args.name == "running-plant":
            return _running_plant(args)
        if args.name == "widths":
            return _widths(args)
        if args.name == "cart-pole":
            return _cart_pole(args)
        if args.name == "arm":  # issue 14: vector actions on the two-link arm (studies/arm.py)
            from .arm import cli as arm_cli
            return arm_cli(args)
        if args.name == "batch":  # issue 16: LSPI and KLSPI from logged data (studies/batch.py)
            from .batch import cli as batch_cli
            return batch_cli(args)
        if args.swingup:
            raise ValueError("--swingup: an option of the cart-pole study only")
        result = run_study(
            args.name, config=args.config, out=args.out, runs=args.runs, seed=args.seed, trials=args.trials,
            full=args.full, workers=args.workers, scheduler=args.scheduler, backend=args.backend,
            overwrite=args.overwrite, progress=not args.no_progress, figures=not args.no_figures)
    except ResumeError as exc:
        print(f"lspi: error: {exc}", file=sys.stderr)
        return 2
    except StudyError as exc:
        print(f"lspi: error: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f"lspi: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. an --out folder that cannot be created, a results file that cannot be read
        print(f"lspi: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("lspi: interrupted; the runs that finished are stored, the same command continues from there",
              file=sys.stderr)
        return 130

    cfg = result.config
    print()
    print(f"{cfg.title}: {cfg.runs} runs x {cfg.trials} trials x {cfg.steps_per_trial} steps per variant, "
          f"seed {cfg.seed}, backend {result.backend}; {result.computed} runs computed, {result.reused} reused, "
          f"{result.wall_seconds:.1f} s")
    print()
    print(result.summary_text)
    print()
    print(f"results in {result.out}/ (trials.csv, trials.parquet, manifest.json)")
    _print_files(result.files.get("figures", []))
    return 0


def _running_plant(args: argparse.Namespace) -> int:
    """`lspi study running-plant`: learning on one continuous trajectory (studies/running_plant.py)."""
    from .running_plant import run_running_plant

    runs = args.runs or (10 if args.full else 3)
    trials = args.trials or (300 if args.full else 100)
    out = args.out or "results/running-plant"
    started = time.perf_counter()
    result = run_running_plant(runs=runs, trials=trials, seed=1 if args.seed is None else args.seed, out=out,
                               backend=args.backend or "native", progress=not args.quiet)
    print()
    print(f"Running plant (pendulum, AOLSPI): {runs} runs x {trials} trial-equivalents of 150 steps per variant, "
          f"{time.perf_counter() - started:.1f} s")
    print()
    print(result["summary_text"])
    print()
    print(f"results in {result['path']}")
    return 0


def _cart_pole(args: argparse.Namespace) -> int:
    """`lspi study cart-pole`: AOLSPI balancing the cart-pole, next to the LQR (studies/cart_pole.py)."""
    from .cart_pole import SELECTED_TRIALS, run_cart_pole

    for option in ("config", "scheduler"):
        if getattr(args, option, None) is not None:
            raise ValueError(f"--{option}: not an option of the cart-pole study (it runs in this process)")
    runs = args.runs or (20 if args.full else 5)
    # --full: more seeds, the same trials (longer runs without selection did not help, docs/cart_pole.md);
    # --trials sets both variants' trials.
    trials = args.trials or 200
    selected_trials = args.trials or SELECTED_TRIALS
    out = args.out or "results/cart-pole"
    started = time.perf_counter()
    result = run_cart_pole(runs=runs, trials=trials, seed=1 if args.seed is None else args.seed, out=out,
                           backend=args.backend or "native", swingup=args.swingup, progress=not args.quiet,
                           selected_trials=selected_trials)
    print()
    print(f"Cart-pole balance (AOLSPI, PILCO cart-pole): {runs} runs per variant, {trials} trials of at most "
          f"100 steps ({selected_trials} with selection), {time.perf_counter() - started:.1f} s")
    print()
    print(result["summary_text"])
    print()
    print(f"results in {result['path']}")
    return 0


def _widths(args: argparse.Namespace) -> int:
    """`lspi study widths`: hand-set kernel widths against the automatic population (studies/widths.py)."""
    from .widths import PLANTS, SMALL_TRIALS, run_widths

    for option in ("config", "backend", "scheduler"):
        if getattr(args, option, None) is not None:
            raise ValueError(f"--{option}: not an option of the widths study (it runs the native plants and "
                             "gymnasium's CartPole-v1 with the library's defaults, on local processes)")
    default = {"pendulum": 4, "car": 20, "cartpole": 10} if args.full else {"pendulum": 1, "car": 10, "cartpole": 2}
    runs = {plant: args.runs or default[plant] for plant in PLANTS}
    trials = {plant: args.trials or (PLANTS[plant][0] if args.full else SMALL_TRIALS[plant]) for plant in PLANTS}
    out = args.out or "results/widths"
    started = time.perf_counter()
    result = run_widths(runs, seed=1 if args.seed is None else args.seed, out=out, workers=args.workers,
                        progress=not args.quiet, trials=trials)
    print()
    print(f"Widths study (AOLSPI from_env, hand-set relative widths against the population): "
          f"{result['computed']} runs computed, {result['reused']} reused, {time.perf_counter() - started:.1f} s")
    print()
    print(result["summary_text"])
    print()
    print(f"results in {result['path']}" + (f", figure {result['figure']}" if result["figure"] else ""))
    return 0


def _load_policy(path: str) -> Any:
    """An agent file, or a population file (whose selected member is the policy)."""
    import zipfile

    from .. import WidthPopulation, load

    if not os.path.isfile(path):
        raise ValueError(f"AGENT: {path!r} is not a file")
    if zipfile.is_zipfile(path):  # an .npz: a population's, or an agent's of lspi 0.1
        try:
            with zipfile.ZipFile(path) as archive:
                population = b"lspi-population" in archive.read("meta.npy")
        except (KeyError, zipfile.BadZipFile, OSError):
            population = False
        if population:
            return WidthPopulation.load(path)
    return load(path)


def _export_fmu(args: argparse.Namespace) -> int:
    """`lspi export-fmu AGENT FMU`: the greedy policy as a controller FMU (lspi.export)."""
    from ..export import export_fmu

    inputs = None if args.inputs is None else [n.strip() for n in args.inputs.split(",")]
    print(export_fmu(_load_policy(args.agent), args.fmu, name=args.name, input_names=inputs,
                     output_name=args.output, value_name=args.value, step_size=args.step_size))
    return 0


def _export_c(args: argparse.Namespace) -> int:
    """`lspi export-c AGENT DIR`: the greedy policy as C99 (lspi.export)."""
    from ..export import export_c
    from ..export.c_source import _check_name

    _check_name(args.name)  # before anything is made
    agent = _load_policy(args.agent)
    os.makedirs(args.dir, exist_ok=True)
    for path in export_c(agent, args.dir, args.name, exp=args.exp):
        print(path)
    return 0


def _print_files(files: List[str]) -> None:
    pngs = [f for f in files if f.endswith(".png")]
    if pngs:
        print("figures:")
        for f in pngs:
            others = [o for o in files if o.rsplit(".", 1)[0] == f.rsplit(".", 1)[0] and o != f]
            print(f"  {f}" + (f"  (+ {', '.join(o.rsplit('.', 1)[1] for o in others)})" if others else ""))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The `amm` command line.

amm reproduce [--quick] [--only NAME ...] [--out DIR]   every experiment of the paper, with a report
amm simulate CONFIG.toml [--out DIR]                     one scenario from a TOML file
amm simulate --list                                      the shipped example scenarios
amm montecarlo STUDY.toml                                Monte Carlo studies (when installed)
amm identify DATA.csv ... --fit a_s,a_f,h0              fit wire parameters to measured traces
amm design TARGET.toml [--track CSV] [--out DIR]         size an ankle for targets; bandwidth
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from . import __version__
from ._extras import MissingExtraError
from .design import cli as design_cli
from .errors import AmmError
from .identify import cli as identify_cli
from .montecarlo import cli as mc_cli

#: What `amm reproduce` and `amm reproduce --quick` cost (user + sys of `/usr/bin/time -v`,
#: beyond-the-paper sweep included) on the machine named by `MEASURED_ON`; CPU seconds, because
#: wall time depends on the machine's load (load average 5 to 9 on its 2 cores while measured).
#: Both measured outright (load average 4 to 6): the quick run 74.1 s (69.4 user + 4.7 sys, 2 min
#: of wall time, with `built_holding`'s two unloaded 2 s holds), the full run 557.7 s (538.5 user
#: + 19.2 sys, 9 min of wall time; with the loaded design's four 10 s holds).
REPRODUCE_CPU_S = 560
QUICK_CPU_S = 75
MEASURED_ON = "a 2-core x86-64 (Intel Xeon, AVX-512, 2026-12-18)"
FULL_RUN_COST = f"about {REPRODUCE_CPU_S} s of CPU"
QUICK_RUN_COST = f"about {QUICK_CPU_S} s of CPU"

EPILOG = f"""\
examples:
  amm reproduce                      run everything ({FULL_RUN_COST}), report in ./amm-report
  amm reproduce --quick --out /tmp/r shortened run for CI ({QUICK_RUN_COST})
  amm reproduce --only table1 torque just Table 1 / Fig. 7 and Fig. 8
  amm simulate --list                the example scenarios shipped with amm
  amm simulate fig07_m4_dorsiflexion one shipped scenario by name (or give a path to a .toml)

CPU times measured on {MEASURED_ON}.

Units are SI (m, s, N, V, A, ohm) with temperatures in degrees C; angles are reported in deg.
"""


def _reproduce_parser(sub: argparse._SubParsersAction) -> None:
    from .reproduce import DEPENDS, EXPERIMENTS

    p = sub.add_parser(
        "reproduce",
        help="run every experiment of the paper and write a report (figures, report.md, results.json)",
        description="Run the paper's experiments on the embedded defaults and write a report folder: "
        "one PNG per figure, report.md (every published number beside ours with the relative "
        "difference, and the assumptions) and results.json.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="experiments: "
        + ", ".join(EXPERIMENTS)
        + "".join(f"; {name} adds {', '.join(needs)}" for name, needs in DEPENDS.items())
        + f". A full run takes {FULL_RUN_COST}, --quick {QUICK_RUN_COST}, measured on {MEASURED_ON}.",
    )
    p.add_argument(
        "--out", "-o", default="amm-report", metavar="DIR", help="report folder (default: %(default)s)"
    )
    p.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        choices=EXPERIMENTS,
        help="run only these experiments (and what they need)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"shortened cooling, 2 s holds and bandwidth sweep from 0.1 Hz, for CI ({QUICK_RUN_COST})",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_reproduce)


def _simulate_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "simulate",
        help="run one AMM, ankle or experiment scenario from a TOML file",
        description="Run a scenario described in TOML ([scenario] kind = amm | ankle | experiment). "
        "The file is validated first; errors name the key and its line. Writes trace.csv, "
        "summary.json and trace.png (experiments: result.json and their figures).",
        epilog="A bare NAME is a shipped example; a path (ending in .toml, or with a '/') is a file.",
    )
    p.add_argument(
        "config",
        nargs="?",
        help="a shipped example by name (see --list), or a scenario file: a path ending in .toml or "
        "holding a '/' (write ./NAME for a file without the suffix). A bare name always means the "
        "shipped example, even where a folder of that name (an earlier run's output) exists",
    )
    p.add_argument("--out", "-o", metavar="DIR", help="output folder (default: ./<scenario name>)")
    p.add_argument("--no-plot", action="store_true", help="do not write the figure")
    p.add_argument("--list", action="store_true", help="list the shipped example scenarios")
    p.add_argument("--check", action="store_true", help="only validate the file")
    p.set_defaults(func=_cmd_simulate)


def build_parser() -> argparse.ArgumentParser:
    """The `amm` argument parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="amm",
        description="amm: simulate and control shape-memory-alloy artificial muscle matrices and the "
        "bionic ankle of Jia et al.; reproduce the paper in one command.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"amm {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    _reproduce_parser(sub)
    _simulate_parser(sub)
    mc_cli.add_parser(sub).set_defaults(func=_cmd_montecarlo)
    identify_cli.add_parser(sub)
    design_cli.add_parser(sub)
    return parser


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    """`amm montecarlo`: the extra's modules are checked first, so a plain `pip install amm`
    gets the install line instead of a traceback from deep inside a study."""
    from ._extras import require
    from .montecarlo import cli as mc_cli

    if not args.list:
        modules = ["scipy", "pyarrow"] + (["distributed"] if args.scheduler else [])
        require("amm montecarlo", "montecarlo", *modules)
    return mc_cli.run(args)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce

    argv = ["reproduce"] + (["--quick"] if args.quick else []) + (["--only", *args.only] if args.only else [])
    argv += ["--out", str(args.out)]
    t0 = time.perf_counter()
    rep = reproduce(args.out, only=args.only, quick=args.quick, progress=not args.no_progress, argv=argv)
    dt = time.perf_counter() - t0
    results = [c for c in rep.comparisons if c.kind == "result"]
    print(
        f"amm reproduce: {len(rep.figures)} figures, {len(rep.comparisons)} numbers "
        f"({len(results)} simulated) in {dt:.1f} s"
    )
    print(f"  report:  {rep.report_md}")
    print(f"  results: {rep.results_json}")
    for name, why in rep.skipped.items():
        print(f"  not run: {name}: {why}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    import json

    from .config import example_configs, load_config, run_config

    if args.list:
        for name, path in sorted(example_configs().items()):
            first = path.read_text(encoding="utf-8").splitlines()[0].lstrip("# ")
            print(f"{name:28s} {first}")
        return 0
    if not args.config:
        print("amm simulate: error: give a CONFIG.toml (or --list for the shipped examples)", file=sys.stderr)
        return 2
    cfg = load_config(args.config)
    if args.check:
        print(f"{args.config}: ok ({cfg.kind} scenario {cfg.name!r})")
        return 0
    out = Path(args.out) if args.out else Path(cfg.name)
    res = run_config(cfg, out, plot=not args.no_plot)
    print(json.dumps(res.summary, indent=1))
    for name, path in res.files.items():
        print(f"  {name}: {path}")
    for warning in res.summary.get("warnings", []):
        print(f"amm simulate: warning: {warning}", file=sys.stderr)
    return 1 if res.summary.get("status", 0) else 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `amm` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args))
    except (AmmError, MissingExtraError) as exc:
        print(f"amm {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. an output folder that cannot be made or written
        where = f": {exc.filename}" if exc.filename else ""
        print(f"amm {args.command}: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("amm: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Instructions per wire-step of the lane kernel at each SIMD level, counted natively.

Runs the core's probe (`cargo build --release -p sma_core --example probe`: the paper's SDS,
8 wires against a 500 N/m spring, 1.2 A at duty 0.3, RK4 dt = 1e-4, one thread) under
`kcount` (ptrace single-stepping of `sma_core::dispatch::run`, so AVX-512 runs for real; valgrind
cannot run it) at two step counts, and divides the difference by the wire-steps between them,
which cancels the set-up. Load-independent and deterministic. Classifies the executed
instructions (vector arithmetic, divisions, compare/select, loads/stores, scalar) and gives the
lane operations (instructions x lanes) per wire-step, the operation count of the ceiling
estimate in docs/DEVELOPING.md, Performance.

With ``--extension``, the same workload (`amm.WireBank`, the race's SDS) runs in a Python process
on the installed extension module `amm._core` of the interpreter given (default: this one), and
its instructions are counted there: the shipped build, with no probe to compile.

    python benches/tools/instructions.py [--probe target/release/examples/probe] [--steps 4 8]
    python benches/tools/instructions.py --extension [--python /path/to/venv/bin/python]
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
KINDS = ("arith", "div", "cmp/select", "load/store/shuffle", "scalar/control")

#: the workload of the probe through the Python API; raises SIGUSR2 (which `kcount` swallows)
#: when the extension is loaded and warm, so that `kcount` sets its breakpoint there
EXTENSION_RUN = """
import signal, sys
import amm
n, steps = int(sys.argv[1]), int(sys.argv[2])
bank = amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=int(sys.argv[3]),
                    load=amm.Load.bias_spring(500.0))
if float(sys.argv[4]) > 0:
    bank.advance(float(sys.argv[4]), current=1.2, duty=0.3, dt=1e-4, threads=1)
signal.raise_signal(signal.SIGUSR2)
bank.advance(steps * 1e-4, current=1.2, duty=0.3, dt=1e-4, threads=1)
"""


def kind(text: str) -> str:
    mn = text.split()[0]
    if re.match(r"v?div[ps]d$", mn):
        return "div"
    if re.match(r"v?(add|sub|mul|max|min)[ps]d$", mn):
        return "arith"
    if re.match(r"v?xorpd$", mn) and not re.match(r"v?xorpd\s+%([xyz]mm\d+),%\1,", text):
        return "arith"  # negation (a sign flip), not the zeroing idiom
    if (mn.startswith(("vcmp", "cmp")) and mn.endswith("pd")) or "blend" in mn or "{%k" in text \
            or re.match(r"v?(and|andn|or)pd$", mn) or mn.startswith("k"):
        return "cmp/select"
    moves = ("broadcast", "insert", "extract", "unpck", "perm", "shuf")
    if re.match(r"v?mov", mn) or any(s in mn for s in moves):
        return "load/store/shuffle"
    return "scalar/control"


def width(text: str) -> int:
    if "%zmm" in text:
        return 8
    if "%ymm" in text:
        return 4
    if "%xmm" in text and text.split()[0].endswith("pd"):
        return 2
    return 1


def histogram(kcount: Path, entry: str, level: str, command: list[str], lib: str | None) -> dict[int, int]:
    with tempfile.NamedTemporaryFile() as out:
        env = dict(os.environ, AMM_SIMD=level, KCOUNT_HIST=out.name)
        if lib:
            env["KCOUNT_LIB"] = lib
        subprocess.run([str(kcount), entry, *command], env=env, check=True, capture_output=True)
        rows = (line.split() for line in Path(out.name).read_text().splitlines())
        return {int(a, 16): int(c) for a, c in rows}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--probe", type=Path, default=ROOT / "target/release/examples/probe")
    ap.add_argument("--levels", nargs="+", default=["sse2", "avx2", "avx512"])
    ap.add_argument("--systems", type=int, default=8)
    ap.add_argument("--wires", type=int, default=8)
    ap.add_argument("--steps", type=int, nargs=2, default=[4, 8])
    ap.add_argument("--extension", action="store_true", help="count in amm._core of --python")
    ap.add_argument("--python", default=sys.executable, help="the interpreter for --extension")
    ap.add_argument("--warm", type=float, default=0.0,
                    help="with --extension: seconds of the drive before counting (0.05: transforming)")
    args = ap.parse_args()
    if args.extension:
        where = subprocess.run([args.python, "-c", "import amm._core as c; print(c.__file__)"],
                               capture_output=True, text=True, check=True).stdout.strip()
        args.probe = Path(where)
    kcount = HERE / "kcount"
    if not kcount.exists():
        subprocess.run(["cc", "-O2", "-o", str(kcount), str(HERE / "kcount.c")], check=True)
    symbols = subprocess.run(["nm", str(args.probe)], capture_output=True, text=True, check=True).stdout
    # `dispatch::run` is generic: one copy per kind of bank (without LTO none is inlined away);
    # the count is of the copy the workload calls, the first that executes any instructions
    entries = [line.split()[0] for line in symbols.splitlines() if "8sma_core8dispatch3run" in line]
    text = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(args.probe)], capture_output=True,
                          text=True, check=True).stdout
    ins = {int(m.group(1), 16): m.group(2) for m in re.finditer(r"^\s+([0-9a-f]+):\s+(.*)$", text, re.M)}
    lo, hi = args.steps
    wire_steps = args.wires * args.systems * (hi - lo)
    print(f"instructions per wire-step in {args.probe} ({args.systems} systems x {args.wires} wires, "
          f"steps {lo} -> {hi})")
    print("| level | total | " + " | ".join(KINDS) + " | lane-ops: arith+div | cmp/select |")
    print("|---|---:|" + "---:|" * (len(KINDS) + 2))
    for level in args.levels:
        if args.extension:
            run = [args.python, "-c", EXTENSION_RUN, str(args.systems)]
            lib: str | None = args.probe.name
            commands = [[*run, str(s), str(args.wires), str(args.warm)] for s in (lo, hi)]
        else:
            run = [str(args.probe), str(args.wires), str(args.systems)]
            lib = None
            commands = [[*run, str(s), "pwm"] for s in (lo, hi)]
        for entry in entries:
            h = [histogram(kcount, entry, level, c, lib) for c in commands]
            if h[1]:
                break
        count: collections.Counter[str] = collections.Counter()
        lanes: collections.Counter[str] = collections.Counter()
        for a in set(h[0]) | set(h[1]):
            n = h[1].get(a, 0) - h[0].get(a, 0)
            if n and a in ins:
                k = kind(ins[a])
                count[k] += n
                lanes[k] += n * width(ins[a])
        cells = " | ".join(f"{count[k] / wire_steps:.1f}" for k in KINDS)
        flops = (lanes["arith"] + lanes["div"]) / wire_steps
        print(f"| {level} | {sum(count.values()) / wire_steps:.1f} | {cells} | {flops:.0f} | "
              f"{lanes['cmp/select'] / wire_steps:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

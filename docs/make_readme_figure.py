"""Draw the README figure: the paper's SDS (8 wires, 500 N/m bias spring, 1.2 A) heated for
0.15 s and cooled, simulated with `amm.simulate`. Run: python docs/make_readme_figure.py"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import amm
import matplotlib.pyplot as plt

trace = amm.simulate(
    amm.WireParams.table_a1(),
    schedule=[(0.15, {"current": 1.2}), (4.85, {"method": "adaptive"})],
    wires=8,
    load=amm.Load.bias_spring(500.0),
    record_every=2e-3,
)
fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(6.4, 6.4), sharex=True)
ax1.plot(trace.time, trace.displacement[:, 0] * 1e3, color="k")
ax1.set_ylabel("contraction (mm)")
ax2.plot(trace.time, trace.temperature[:, 0], color="tab:red")
ax2.axhline(79.7, ls="--", color="tab:red", lw=0.8, label="$A_f$")
ax2.axhline(54.5, ls=":", color="tab:blue", lw=0.8, label="$M_s$")
ax2.set_ylabel("temperature (°C)")
ax2.legend(loc="upper right", frameon=False)
ax3.plot(trace.time, trace.resistance[:, 0] / trace.resistance[0, 0], color="tab:green")
ax3.set_ylabel("$R/R_0$")
ax3.set_xlabel("time (s)")
ax3.set_xlim(0, 5)
fig.suptitle("One SDS (Table A1): 1.2 A for 150 ms, then free cooling")
fig.tight_layout()
out = Path(__file__).parent / "figures" / "sds_pulse.png"
fig.savefig(out, dpi=110)
print(out)

"""A first look at rpas_c2 from Python: RCP metrics, one flight and its
trajectory, a small sweep read with pandas, its envelope, and a figure.

    pip install ./crates/rpas-py matplotlib pandas
    python examples/python/quickstart.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import rpas_c2


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="rpas-c2-"))
    out.mkdir(parents=True, exist_ok=True)

    m = rpas_c2.rcp(0.95, 0.05)
    print(f"P_A = 0.95, eps = 50 ms: P_comm = {m['communicability']:.4f}, "
          f"RCP 240 {'met' if m['compliance']['complies'] else 'not met'}")

    for autonomy in ("remote-pilot", "remote-autopilot"):
        f = rpas_c2.fly("paper-s1", availability=0.95, latency_s=0.05, seed=7, autonomy=autonomy)
        print(f"{autonomy:>16}: success={f.success} completion_time_s={f.completion_time_s} "
              f"failure={f.failure_reason}")

    flight = rpas_c2.fly("paper-s1", availability=1.0, latency_s=0.035, seed=7)
    track = flight.trajectory().to_pandas()

    rows = rpas_c2.sweep("paper-s2", samples=200, seed=1, out=out / "sweep", progress=True)
    df = rows.to_pandas()
    print(f"sweep: {len(df)} rows, success rate {df['success'].mean():.3f}")
    cells = rpas_c2.envelope(out / "sweep", bins=5).to_pandas()
    print(cells[["pa_lo", "eps_lo_s", "count", "success_rate", "wilson_lo", "wilson_hi"]].head())

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    a.plot(track["east_ft"], track["north_ft"])
    a.plot([w[0] for w in rpas_c2.Mission.preset("paper-s1").waypoints],
           [w[1] for w in rpas_c2.Mission.preset("paper-s1").waypoints], "ro")
    a.set(xlabel="east (ft)", ylabel="north (ft)", title="paper-s1, P_A = 1, eps = 35 ms")
    b.plot(track["t_s"], track["aileron_deg"])
    b.set(xlabel="t (s)", ylabel="aileron (deg)", title="the aileron in a roll limit cycle")
    fig.tight_layout()
    fig.savefig(out / "quickstart.png")
    print(f"figure: {out / 'quickstart.png'}")


if __name__ == "__main__":
    main()

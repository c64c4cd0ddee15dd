"""The Python package against the `rpas` program: the same numbers (bit for
bit where the CLI prints them), tables that pandas, polars and matplotlib
take, and bad input raising ValueError naming the argument.

The `rpas` binary is $RPAS_BIN, else the workspace's target/release/rpas or
target/debug/rpas.
"""

import json
import math
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

import rpas_c2

ROOT = Path(__file__).resolve().parents[3]


def rpas_bin() -> str:
    env = os.environ.get("RPAS_BIN")
    if env:
        return env
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "rpas"
        if p.exists():
            return str(p)
    pytest.skip("no rpas binary: set RPAS_BIN")


def rpas_json(*args: str) -> dict:
    out = subprocess.run([rpas_bin(), *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_rcp_equals_the_cli():
    got = rpas_c2.rcp(0.95, 0.05, message_bits=448, bitrate_bps=2400)
    want = rpas_json(
        "rcp", "--availability", "0.95", "--latency", "0.05", "--message-bits", "448", "--bitrate", "2400"
    )
    assert got == want
    inv = rpas_c2.rcp(0.9, 0.02, required_communicability=0.8, bitrate_bps="acars")
    want = rpas_json(
        "rcp", "--availability", "0.9", "--latency", "0.02", "--required-communicability", "0.8"
    )
    assert inv == want


def test_missions_and_editable_waypoints():
    assert "paper-s1" in rpas_c2.missions()
    m = rpas_c2.Mission.preset("paper-s2")
    assert len(m.waypoints) == 3
    full = rpas_c2.fly(m, trajectory_rate_hz=None)
    assert full.success
    m.waypoints = m.waypoints[:1]
    short = rpas_c2.fly(m, trajectory_rate_hz=None)
    assert short.success and len(short.waypoint_times_s) == 1
    assert short.completion_time_s < full.completion_time_s
    text = """
time_limit_s = 100
[initial]
vt_ftps = 540
alpha_deg = 2.1215
alt_ft = 3800
power = 9
[[waypoints]]
east_ft = 0
north_ft = 5000
alt_ft = 3800
"""
    t = rpas_c2.Mission.from_toml(text)
    assert t.waypoints == [(0.0, 5000.0, 3800.0)]
    assert rpas_c2.fly(t, trajectory_rate_hz=None).success


@pytest.mark.parametrize(
    "settings",
    [
        {},
        {"autonomy": "remote-autopilot", "lost_link": "hold-last"},
        {"integrator": "rk4", "rk4_step": 0.005, "capture": "grid"},
        {"station": "sampled", "frame_rate_hz": 50, "jitter": "uniform", "jitter_s": 0.005},
    ],
)
def test_fly_equals_the_cli_bit_for_bit(settings):
    f = rpas_c2.fly("paper-s2", 0.93, 0.03, seed=5, sample=2, **settings)
    flags = []
    for k, v in settings.items():
        flags += ["--" + k.replace("_", "-"), str(v)]
    want = rpas_json(
        "fly", "--mission", "paper-s2", "--availability", "0.93", "--latency", "0.03",
        "--seed", "5", "--sample", "2", *flags,
    )
    for key in ("success", "completion_time_s", "failure_reason", "waypoint_times_s", "steps",
                "rhs_evaluations", "link_on_fraction", "configuration"):
        assert getattr(f, key) == want[key], key
    # The same bits, not merely close.
    if want["completion_time_s"] is not None:
        assert f.completion_time_s.hex() == float(want["completion_time_s"]).hex()
    assert set(f.fields()) <= set(want) | {"mission_arg"}


def test_trajectory_table_has_the_cli_columns_and_plots(tmp_path):
    f = rpas_c2.fly("paper-s1", 0.95, 0.05, seed=7, trajectory_rate_hz=10)
    table = f.trajectory()
    csv = tmp_path / "t.csv"
    subprocess.run(
        [rpas_bin(), "fly", "--mission", "paper-s1", "--availability", "0.95", "--latency", "0.05",
         "--seed", "7", "--rate", "10", "--trajectory", str(csv)],
        check=True, capture_output=True,
    )
    header = csv.read_text().splitlines()[0].split(",")
    assert table.column_names == header
    df = table.to_pandas()
    assert len(df) == len(csv.read_text().splitlines()) - 1
    assert df["t_s"].iloc[1] == pytest.approx(0.1)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot(df["east_ft"], df["north_ft"])
    png = tmp_path / "track.png"
    fig.savefig(png)
    assert png.stat().st_size > 5000


def test_sweep_reads_with_pandas_and_polars_and_has_an_envelope(tmp_path):
    out = tmp_path / "s"
    rows = rpas_c2.sweep("paper-s2", samples=12, seed=3, out=out, progress=False, chunk_size=4)
    assert rows.num_rows == 12
    assert rows.column_names[:4] == ["index", "p_a", "eps_s", "seed"]
    again = rpas_c2.read_sweep(out)
    assert again.equals(rows)
    df = rows.to_pandas()
    assert list(df["index"]) == list(range(12))
    assert df["p_a"].between(0.5, 1.0).all()
    import polars as pl

    pf = pl.from_arrow(rows)
    assert pf.height == 12 and pf["success"].dtype == pl.Boolean
    # The same rows as the CLI's sweep of the same seed.
    cli = tmp_path / "cli"
    subprocess.run(
        [rpas_bin(), "sweep", "--mission", "paper-s2", "--samples", "12", "--seed", "3",
         "--chunk-size", "4", "--quiet", "--out", str(cli)],
        check=True, capture_output=True,
    )
    assert rpas_c2.read_sweep(cli).equals(rows)
    cells = rpas_c2.envelope(out, bins=4)
    assert cells.num_rows == 16
    c = cells.to_pandas()
    assert c["count"].sum() == 12
    full = c[c["count"] > 0]
    assert (full["wilson_lo"] <= full["success_rate"]).all()
    assert (full["success_rate"] <= full["wilson_hi"]).all()


def test_ctrl_c_stops_a_sweep_cleanly_and_resume_completes_it(tmp_path):
    out = tmp_path / "interrupted"
    n = 1500

    # Ctrl-C once the first chunk is written (not after a fixed time, which
    # depends on how fast the sweep starts).
    def interrupt_after_the_first_chunk():
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and not any((out / "chunks").glob("*.parquet")):
            time.sleep(0.002)
        os.kill(os.getpid(), signal.SIGINT)

    # Python turns SIGINT into KeyboardInterrupt only if the process did not
    # inherit it ignored; a test runner started as a background job of a
    # non-interactive shell does inherit it so (the sweep then runs to the
    # end): the handler is set here for the test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        killer = threading.Thread(target=interrupt_after_the_first_chunk, daemon=True)
        killer.start()
        with pytest.raises(KeyboardInterrupt):
            rpas_c2.sweep("paper-s2", samples=n, seed=9, out=out, threads=1, progress=False,
                          chunk_size=10)
        killer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert (out / "manifest.json").exists()
    with pytest.raises(ValueError, match="missing"):
        rpas_c2.read_sweep(out)  # incomplete
    chunks = len(list((out / "chunks").glob("*.parquet")))
    assert 0 < chunks < n // 10
    rows = rpas_c2.sweep("paper-s2", samples=n, seed=9, out=out, progress=False, chunk_size=10,
                         resume=True)
    # No sample lost or run twice (the rows' bits across a resume are the
    # Rust tests' subject).
    assert rows.num_rows == n
    assert rows.column("index").to_pylist() == list(range(n))


def test_failure_probability_equals_the_cli_and_its_weights_read(tmp_path):
    out = tmp_path / "rare"
    kw = dict(samples=40, pilot_samples=30, ce_levels=2, min_pilot_failures=3, seed=7)
    r = rpas_c2.failure_probability("paper-s2", 0.999, out, progress=False, scan_points=2, **kw)
    e = r["estimate"]
    assert 0 < e["estimate"] < 0.1 and e["flights"] == 40
    assert e["interval_95"][0] <= e["estimate"] <= e["interval_95"][1]
    assert r["scan_estimate"] > 0 and len(r["scan"]["points"]) == 2
    rows = rpas_c2.read_weights(out)
    assert rows.num_rows == 40 and "log_weight" in rows.column_names
    df = rows.to_pandas()
    # The estimate is the weighted failure fraction (forced: the no-outage
    # flight succeeds, so p = (1 - p0) mean(L 1_fail)).
    p0 = e["no_outage"]["probability"]
    import numpy as np

    mean = float(np.mean(np.exp(df["log_weight"]) * (~df["success"])))
    assert abs((1 - p0) * mean - e["estimate"]) <= 1e-12 * e["estimate"]
    # The same estimate, bit for bit, as `rpas rare` of the same settings.
    cli = tmp_path / "cli"
    out_json = subprocess.run(
        [rpas_bin(), "rare", "--mission", "paper-s2", "--pa", "0.999", "--samples", "40",
         "--pilot-samples", "30", "--ce-levels", "2", "--min-pilot-failures", "3", "--seed", "7",
         "--scan-points", "2", "--quiet", "--json", "--out", str(cli)],
        check=True, capture_output=True, text=True,
    ).stdout
    cell = json.loads(out_json)["cells"][0]
    assert cell["result"]["estimate"] == e
    assert cell["scan_estimate"] == r["scan_estimate"]
    assert rpas_c2.read_weights(cli / "pa-0.999_eps-0").equals(rows)


@pytest.mark.parametrize(
    "call, needle",
    [
        (lambda: rpas_c2.fly("paper-s2", availability=1.5), "availability"),
        (lambda: rpas_c2.fly("paper-s2", availability=math.nan), "availability"),
        (lambda: rpas_c2.fly("paper-s2", latency_s=-0.1), "latency_s"),
        (lambda: rpas_c2.fly("paper-s2", autonomy="drone"), "autonomy"),
        (lambda: rpas_c2.fly("paper-s2", rtol=0.5), "rtol"),
        (lambda: rpas_c2.fly("paper-s2", integrator="rk4", rtol=1e-6), "rtol"),
        (lambda: rpas_c2.fly("paper-s2", colour="red"), "colour"),
        (lambda: rpas_c2.fly("nope"), "mission"),
        (lambda: rpas_c2.Mission.preset("nope"), "preset"),
        (lambda: rpas_c2.rcp(1.2, 0.05), "availability"),
        (lambda: rpas_c2.rcp(0.9, math.nan), "latency_s"),
        (lambda: rpas_c2.envelope(".", bins=0), "bins"),
        (lambda: rpas_c2.failure_probability("paper-s2", 1.0, "."), "p_a"),
        (lambda: rpas_c2.failure_probability("paper-s2", 0.99, ".", alpha=1.0), "alpha"),
        (lambda: rpas_c2.failure_probability("paper-s2", 0.99, ".", station="sampled"), "forcing"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()


def test_help_and_stubs_are_useful():
    assert "availability" in rpas_c2.fly.__doc__
    import inspect

    sig = inspect.signature(rpas_c2.fly)
    assert sig.parameters["trajectory_rate_hz"].default == 30.0
    assert sig.parameters["availability"].default == 1.0
    assert "KeyboardInterrupt" in rpas_c2.sweep.__doc__
    stubs = Path(rpas_c2.__file__).with_name("__init__.pyi")
    assert stubs.exists() and "def fly(" in stubs.read_text()
    assert "lost_link" in rpas_c2.option_names()


def test_option_names_are_the_flags_of_every_simulating_command():
    """One declaration: the keywords are the `rpas` flags, in the same order."""
    import re

    names = rpas_c2.option_names()
    assert len(names) == len(set(names)) >= 20
    for command in ("fly", "sweep", "rare"):
        help_text = subprocess.run(
            [rpas_bin(), command, "--help"], check=True, capture_output=True, text=True
        ).stdout
        flags = re.findall(r"^\s+--([a-z0-9-]+)", help_text, flags=re.M)
        declared = [f for f in flags if f.replace("-", "_") in names]
        assert declared == [n.replace("_", "-") for n in names], command

"""rpas_c2: how the C2 link's latency and loss change the chance that a
remotely piloted aircraft completes its mission, from Python.

Backed by the rpas-c2 Rust crates (the same code as the ``rpas`` program):

- ``rcp(availability, latency_s, ...)``: the closed-form RCP metrics, the
  dict of ``rpas rcp --json``.
- ``missions()``, ``Mission.preset(name)``, ``Mission.from_toml(text_or_path)``:
  missions, their waypoints readable and editable.
- ``fly(mission, availability, latency_s, seed=0, sample=0, **settings)``:
  one flight (a ``Flight`` with the fields of ``rpas fly --json`` and
  ``.trajectory()`` as a pyarrow Table).
- ``sweep(mission, samples, seed, out, threads=0, progress=True, **settings)``,
  ``read_sweep(dir)``, ``envelope(dir, bins=25)``: Monte Carlo sweeps over
  (P_A, eps), their rows and their histogram cells with Wilson bounds, as
  pyarrow Tables.
- ``failure_probability(mission, p_a, out, eps_s=0.0, samples=10000, ...)``,
  ``read_weights(out)``: failure probabilities too small for plain Monte
  Carlo (importance sampling of the link's outages, ``rpas rare``), as a
  dict, and the final stage's rows with ``log_weight`` as a pyarrow Table.

Settings are keywords with the ``rpas`` flags' names
(``autonomy="remote-autopilot"``, ``lost_link="hold-last"``,
``integrator="rk4"``, ...; ``option_names()`` lists them). Bad input raises
``ValueError`` naming the argument and its range.
"""

from ._rpas_c2 import (
    Flight,
    Mission,
    __version__,
    envelope,
    failure_probability,
    fly,
    missions,
    option_names,
    rcp,
    read_sweep,
    read_weights,
    sweep,
)

__all__ = [
    "Flight",
    "Mission",
    "__version__",
    "envelope",
    "failure_probability",
    "fly",
    "missions",
    "option_names",
    "rcp",
    "read_sweep",
    "read_weights",
    "sweep",
]

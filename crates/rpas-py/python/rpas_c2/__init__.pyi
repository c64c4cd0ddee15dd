"""Type stubs of rpas_c2 (see the module's docstring)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Tuple, Union

import pyarrow

__version__: str

Setting = Union[str, int, float]
"""A simulator setting's value: a name (``"remote-autopilot"``) or a number."""

def rcp(
    availability: float,
    latency_s: float,
    message_bits: float = 448.0,
    bitrate_bps: Union[float, str, None] = None,
    cycle_rate: Optional[float] = None,
    mean_outage_s: Optional[float] = None,
    spec: str = "rcp240",
    required_communicability: Optional[float] = None,
) -> Dict[str, Any]:
    """The closed-form RCP metrics of a two-state Markov C2 link: the dict of
    ``rpas rcp --json`` (availability, continuity, communicability,
    transaction_time_s, lambda_on_per_s, compliance, ...)."""

def missions() -> List[str]:
    """The built-in mission presets' names."""

class Mission:
    """A waypoint mission; ``waypoints`` can be read and replaced."""

    @staticmethod
    def preset(name: str) -> "Mission":
        """The preset ``name`` (one of ``missions()``); ValueError if unknown."""
    @staticmethod
    def from_toml(text_or_path: str) -> "Mission":
        """A mission from a mission file's TOML text or path; ValueError naming the key."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def time_limit_s(self) -> float: ...
    @property
    def capture_range_ft(self) -> float: ...
    @property
    def waypoints(self) -> List[Tuple[float, float, float]]:
        """``[(east_ft, north_ft, alt_ft), ...]``, flown in order."""
    @waypoints.setter
    def waypoints(self, value: List[Tuple[float, float, float]]) -> None: ...
    @property
    def initial_state(self) -> Dict[str, float]:
        """The 13 named initial states (ft, rad, rad/s, ft/s, percent)."""

class Flight:
    """One flight: the fields of ``rpas fly --json`` as attributes."""

    mission: str
    configuration: str
    autonomy: str
    lost_link: str
    arrival: str
    station: str
    latency_model: str
    availability: float
    latency_s: float
    uplink_latency_s: float
    downlink_latency_s: float
    seed: int
    sample: int
    success: bool
    completion_time_s: Optional[float]
    failure_reason: Optional[str]
    failure_detail: Optional[str]
    failure_time_s: Optional[float]
    waypoint_times_s: List[float]
    link_on_fraction: float
    closest_miss_ft: Optional[float]
    steps: int
    steps_rejected: int
    rhs_evaluations: int
    def to_dict(self) -> Dict[str, Any]:
        """The record as a dict (the object of ``rpas fly --json``)."""
    def fields(self) -> List[str]:
        """The names of the record's fields."""
    def trajectory(self) -> pyarrow.Table:
        """The trajectory with the columns of ``rpas fly --trajectory``."""

def fly(
    mission: Union[Mission, str],
    availability: float = 1.0,
    latency_s: float = 0.0,
    seed: int = 0,
    sample: int = 0,
    *,
    uplink_latency_s: Optional[float] = None,
    downlink_latency_s: Optional[float] = None,
    trajectory_rate_hz: Optional[float] = 30.0,
    compat: Optional[str] = None,
    **settings: Setting,
) -> Flight:
    """Flies one mission with the C2 link in the loop, as ``rpas fly`` does;
    settings are keywords with the ``rpas`` flags' names."""

def sweep(
    mission: Union[Mission, str],
    samples: int,
    seed: int,
    out: Union[str, "PathLike[str]"],
    threads: int = 0,
    progress: bool = True,
    *,
    resume: bool = False,
    chunk_size: int = 1024,
    pa_min: float = 0.5,
    pa_max: float = 1.0,
    eps_min_s: float = 0.0,
    eps_max_s: float = 0.1,
    **settings: Setting,
) -> pyarrow.Table:
    """Runs a Monte Carlo sweep with the real driver into ``out`` and returns
    its rows; Ctrl-C stops cleanly and ``resume=True`` continues."""

def read_sweep(dir: Union[str, "PathLike[str]"]) -> pyarrow.Table:
    """The rows of the complete sweep in ``dir``."""

def envelope(dir: Union[str, "PathLike[str]"], bins: int = 25) -> pyarrow.Table:
    """The sweep's ``bins x bins`` histogram cells with Wilson 95 % bounds."""

def option_names() -> List[str]:
    """The simulator settings ``fly`` and ``sweep`` take as keywords."""

def failure_probability(
    mission: Union[Mission, str],
    p_a: float,
    out: Union[str, "PathLike[str]"],
    eps_s: float = 0.0,
    *,
    samples: int = 10000,
    pilot_samples: int = 1000,
    ce_levels: int = 4,
    min_pilot_failures: int = 20,
    alpha: float = 0.1,
    forcing: bool = True,
    seed: int = 0,
    threads: int = 0,
    scan_points: int = 0,
    progress: bool = True,
    **settings: Setting,
) -> Dict[str, Any]:
    """The failure probability at ``(p_a, eps_s)`` by importance sampling of
    the link's outages, as ``rpas rare`` estimates it into ``out`` (running
    again resumes): the dict of ``estimate.json``, with ``scan_estimate``
    and ``scan`` when ``scan_points > 0``."""

def read_weights(dir: Union[str, "PathLike[str]"]) -> pyarrow.Table:
    """The final stage's rows of the estimate in ``dir`` with ``log_weight``."""

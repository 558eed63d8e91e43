"""System parameters of the RIS-assisted UAV charging and data-collection model.

Every field is in SI units. Names follow the symbols of the specification
(``docs/system-model.md``) in snake case. Defaults marked *calibrated* were
chosen by the measurement shown on that page.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

PHASE_CONTROLLERS = ("ao", "optimal", "fixed", "random", "off")
LAYOUTS = ("uniform", "clustered", "mixed", "varied")  # device layouts (`ris_torchrl.envs.ris_uav.device_layout`)
HARVEST_MODELS = ("linear", "logistic")
ENERGY_ACCOUNTINGS = ("packet", "corrected", "paper")
MOVE_FRAMES = ("toward", "absolute")
AOI_REWARDS = ("mean", "delta")

# the fields that must be finite numbers above 0 (`SystemConfig.validate`)
POSITIVE_FIELDS = (
    *"x_max y_max t_d h_u a_max spacing f_c k1 k2 k3 alpha_0 p_u p_d sigma2 bandwidth e_max omega".split(),
    *"harvest_saturation harvest_steepness harvest_midpoint cluster_spread p_s p_m u_r v_h rho g".split(),
)
SPEED_OF_LIGHT = 299_792_458.0
LARGEST = 1e30  # bound of every magnitude: the model runs in float32
SMALLEST = 1e-30  # smallest positive value of a scale (an energy over omega, a ratio over E_max stays finite)


@dataclass
class SystemConfig:
    """All parameters of the system model (docs/system-model.md, "Defaults"), validated on construction."""

    # --- scenario -----------------------------------------------------------------
    x_max: float = 400.0
    """Width of the area along x, m (the area is [0, x_max] x [0, y_max])."""
    y_max: float = 400.0
    """Height of the area along y, m."""
    n_devices: int = 10
    """N, number of IoT devices, placed by ``layout``."""
    layout: str = "uniform"
    """How a device layout is drawn: uniform over the area; clustered (each device near one of
    ``clusters`` centres drawn uniformly, a Gaussian offset of std ``cluster_spread`` per axis,
    clipped to the area); mixed (each device uniform or clustered, one chance in two); varied (each
    layout uniform, clustered or mixed, one chance in three: a training distribution over all three)."""
    clusters: int = 3
    """Cluster centres of a clustered or mixed layout."""
    cluster_spread: float = 30.0
    """Standard deviation of a device's offset from its cluster's centre, per axis, m."""
    layout_seed: int = 0
    """Seed of the fixed device layout."""
    resample_layout: bool = False
    """Draw a new device layout at every reset (from the environment's generator)."""
    device_positions: list[Any] | None = None
    """Explicit device positions [[x, y], ...] in m; overrides the random layout."""
    n_slots: int = 120
    """T, slots per episode."""
    t_d: float = 1.0
    """Slot duration, s."""
    h_u: float = 15.0
    """H_U, UAV flight altitude, m (chosen by the link budget)."""
    uav_start: list[Any] = field(default_factory=lambda: [0.0, 0.0])
    """q_U[0], UAV start position (x, y), m."""
    random_start: bool = False
    """Draw the UAV start uniformly in the area at every reset."""
    a_max: float = 20.0
    """Maximum move per slot along x and along y, m."""
    move_frame: str = "toward"
    """Frame of the action's move: toward (an offset in [-2 a_max, 2 a_max]^2 added to the move
    toward the scheduled device clipped to a_max, the sum clipped again; same reachable moves)
    or absolute (the paper's (a_x, a_y) in [-a_max, a_max]^2)."""
    observe_offsets: bool = True
    """Append each device's offset from the UAV, (q_n - q_U) / area, to the observation;
    False gives the paper's state of Eq. (23) exactly."""

    # --- RIS ------------------------------------------------------------------------
    m_r: int = 8
    """M_r, RIS rows (along x)."""
    m_c: int = 8
    """M_c, RIS columns (along y)."""
    spacing: float = 0.5
    """Element spacing d_r = d_c, in carrier wavelengths."""
    ris_positions: list[Any] = field(default_factory=lambda: [[200.0, 200.0, 20.0]])
    """q_I of each RIS (x, y, z), m. Several RISs: the one nearest the scheduled device serves (Remark 1)."""
    resample_ris: bool = False
    """Draw every RIS's (x, y) uniformly over the area at every reset, its height z kept (from the
    environment's generator): a deployment whose surfaces are not where training saw them."""
    resample_ris_share: float = 1.0
    """With ``resample_ris``, the chance that an episode's RISs are drawn anew (drawn per env at
    every reset); the others keep ``ris_positions`` (1: every episode; below 1 a training mixture
    of the configured placement and placements anywhere)."""
    one_ris_share: float = 0.0
    """With ``resample_ris`` and several ``ris_positions``, the chance that an episode has one RIS
    only (drawn per env at every reset): every surface placed on the first, and coincident surfaces
    serve as one (the nearest serves, Remark 1). A training mixture of RIS counts 1 to R; inert,
    like ``resample_ris_share``, without ``resample_ris`` (a trained run's fixed test scenarios)."""
    bits: int = 2
    """b, phase quantisation bits (2^b levels)."""
    phase: str = "ao"
    """Phase controller: one of ao, optimal, fixed, random, off (docs/system-model.md, "RIS phase controllers")."""
    ao_iters: int = 5
    """Maximum sweeps of the AO-RIS coordinate ascent (Algorithm 3)."""

    # --- radio --------------------------------------------------------------------------
    f_c: float = 2e9
    """Carrier frequency, Hz."""
    k1: float = 3.5
    """Path-loss exponent of the UAV-IoTD link (obstructed)."""
    k2: float = 2.0
    """Path-loss exponent of the UAV-RIS link (LoS)."""
    k3: float = 2.2
    """Path-loss exponent of the RIS-IoTD link."""
    r_ud: float = 1.0
    """Rician factor of the UAV-IoTD link."""
    r_rd: float = 1.0
    """Rician factor of the RIS-IoTD link."""
    alpha_0: float = 1e-3
    """Channel gain at the reference distance of 1 m (linear)."""
    p_u: float = 1.0
    """P_U, UAV transmit power, W (30 dBm)."""
    p_d: float = 1e-6
    """P_D, IoTD transmit power, W (-30 dBm)."""
    sigma2: float = 1e-13
    """sigma^2, noise power, W (-100 dBm)."""
    bandwidth: float = 1e6
    """B, bandwidth, Hz (B = 1 reproduces the paper's bit/s/Hz units)."""

    # --- energy ----------------------------------------------------------------------------
    eta: float = 0.7
    """Energy-harvesting efficiency of the linear model (Eq. 8), in (0, 1]."""
    harvest: str = "linear"
    """Harvest model: linear (Eq. 8) or logistic (saturating, Remark 3)."""
    harvest_saturation: float = 2e-6
    """Logistic model: maximum harvested power, W."""
    harvest_steepness: float = 1.5e6
    """Logistic model: steepness a, 1/W."""
    harvest_midpoint: float = 1e-6
    """Logistic model: received power at the inflection b, W."""
    harvesting: bool = True
    """Energy harvesting on; off forces delta = 0 (the no-EH ablation)."""
    e_max: float = 2e-6
    """E_max, device energy buffer, J (calibrated)."""
    e_init: float = 1.0
    """E_B[0] as a fraction of E_max."""
    z_min: float = 1e4
    """Z_min, bits an upload must carry to reset the AoI (calibrated)."""
    energy_accounting: str = "packet"
    """packet: an upload spends P_D times the time its Z_min bits take (the whole window if it
    fails); corrected: it spends the whole window (t_d - delta) P_D; both check the buffer after
    charging. paper: Eqs. (11), (16) literally (nothing spent, pre-harvest check)."""

    # --- propulsion (Eq. 13; Zeng et al. 2019) ---------------------------------------------
    p_s: float = 79.85
    """Blade profile power in hover, W."""
    p_m: float = 88.63
    """Induced power in hover, W."""
    u_r: float = 120.0
    """Rotor blade tip speed, m/s."""
    v_h: float = 4.03
    """Mean rotor induced velocity in hover, m/s."""
    d0: float = 0.6
    """Fuselage drag ratio."""
    rho: float = 1.225
    """Air density, kg/m^3."""
    z: float = 0.05
    """Rotor solidity."""
    g: float = 0.503
    """Rotor disc area, m^2."""

    # --- reward (Eq. 25) ----------------------------------------------------------------------
    aoi_reward: str = "mean"
    """mean: r_A = -A[t] (sums to -f1); delta: r_A = sum_n (A_n[t-1] - A_n[t])."""
    omega: float = 20.0
    """Energy scale of r_E = -E_U / omega, J (calibrated)."""
    r1: float = -10.0
    """Penalty of a move that left the area (Eq. 26)."""

    def __post_init__(self) -> None:
        self.validate()

    @property
    def wavelength(self) -> float:
        """Carrier wavelength lambda, m."""
        return SPEED_OF_LIGHT / self.f_c

    @property
    def n_elements(self) -> int:
        """M = M_r * M_c, reflecting elements per RIS."""
        return self.m_r * self.m_c

    @classmethod
    def from_config(cls, node) -> SystemConfig:
        """The validated SystemConfig of a config node (e.g. a run's ``cfg.env``, an OmegaConf
        ``DictConfig``, or a plain mapping of field values)."""
        from omegaconf import DictConfig, OmegaConf

        values = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node)
        return cls(**values)

    def replace(self, **changes) -> SystemConfig:
        """A validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def validate(self) -> None:
        """Raise ``ValueError`` naming the field, its value and the allowed range."""

        def fail(name, value, allowed):
            raise ValueError(f"SystemConfig.{name}={value!r} is invalid: allowed {allowed}")

        def positive(name):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and SMALLEST <= value <= LARGEST):
                fail(name, value, f"a number in [{SMALLEST:g}, {LARGEST:g}]")

        def integer_in(name, low, high):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                fail(name, value, f"an integer in [{low}, {high}]")

        def choice(name, options):
            value = getattr(self, name)
            if value not in options:
                fail(name, value, f"one of {', '.join(options)}")

        for name in POSITIVE_FIELDS:
            positive(name)
        for name in ("d0", "z", "z_min", "r_ud", "r_rd"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 <= value <= LARGEST):
                fail(name, value, f"a number in [0, {LARGEST:g}]")
        for name, low, high in (
            ("n_devices", 1, 4096),
            ("n_slots", 1, 10**6),
            ("m_r", 1, 256),
            ("m_c", 1, 256),
            ("bits", 1, 8),
            ("ao_iters", 1, 1000),
            ("layout_seed", 0, 2**63 - 1),
            ("clusters", 1, 4096),
        ):
            integer_in(name, low, high)
        if not 0 < self.eta <= 1:
            fail("eta", self.eta, "(0, 1]")
        for name in ("resample_ris_share", "one_ris_share"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0 <= value <= 1):
                fail(name, value, "[0, 1] (a chance per episode)")
        if not 0 <= self.e_init <= 1:
            fail("e_init", self.e_init, "[0, 1] (a fraction of e_max)")
        if not (isinstance(self.r1, (int, float)) and -LARGEST <= self.r1 <= 0):
            fail("r1", self.r1, f"a number in [-{LARGEST:g}, 0] (a penalty)")
        choice("phase", PHASE_CONTROLLERS)
        if self.phase == "fixed" and self.bits < 2:
            fail("bits", self.bits, "an integer >= 2 with phase='fixed' (pi/2 must be a level)")
        choice("harvest", HARVEST_MODELS)
        choice("energy_accounting", ENERGY_ACCOUNTINGS)
        choice("move_frame", MOVE_FRAMES)
        choice("aoi_reward", AOI_REWARDS)
        choice("layout", LAYOUTS)

        def points(name, size):
            value = getattr(self, name)
            ok = isinstance(value, (list, tuple)) and all(
                isinstance(p, (list, tuple))
                and len(p) == size
                and all(isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in p)
                for p in value
            )
            if not ok:
                fail(name, value, f"a list of [{', '.join('xyz'[:size])}] lists of finite numbers")

        points("ris_positions", 3)
        if self.device_positions is not None:
            points("device_positions", 2)
        start = self.uav_start
        pair = isinstance(start, (list, tuple)) and len(start) == 2
        if not (pair and 0 <= start[0] <= self.x_max and 0 <= start[1] <= self.y_max):
            fail("uav_start", self.uav_start, f"[x, y] inside [0, x_max={self.x_max}] x [0, y_max={self.y_max}]")
        if len(self.ris_positions) < 1:
            fail("ris_positions", self.ris_positions, "a non-empty list of [x, y, z]")
        for ris in self.ris_positions:
            if len(ris) != 3 or not 0 <= ris[0] <= self.x_max or not 0 <= ris[1] <= self.y_max or not ris[2] >= 0:
                fail(
                    "ris_positions",
                    self.ris_positions,
                    f"[x, y, z] with x in [0, x_max={self.x_max}], y in [0, y_max={self.y_max}], z >= 0",
                )
        if self.device_positions is not None:
            if len(self.device_positions) != self.n_devices:
                fail("device_positions", self.device_positions, f"a list of n_devices={self.n_devices} [x, y] pairs")
            for pos in self.device_positions:
                if len(pos) != 2 or not (0 <= pos[0] <= self.x_max and 0 <= pos[1] <= self.y_max):
                    fail(
                        "device_positions",
                        self.device_positions,
                        f"[x, y] pairs inside [0, x_max={self.x_max}] x [0, y_max={self.y_max}]",
                    )

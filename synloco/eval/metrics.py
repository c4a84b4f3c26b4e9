"""Locomotion metrics of SYNLOCO Sec. V (docs/paper_readings.md Sec. 7), computed from the simulator's true state.

Every function is a plain function of numpy arrays, time-major: ``(T, ...)``
for one robot or ``(T, N, ...)`` for a batch. Legs are ordered FR, FL, RR, RL
(:data:`synloco.keys.LEG_NAMES`); the inputs are the env's keys of
:mod:`synloco.keys` stacked over time (``foot_contact``, ``foot_pos_b``,
``base_lin_vel``, ``projected_gravity``, ``base_height``, ...).

What the paper measured on the real Go1, and the function for each:

- trot at about 1.5 Hz, stance longer than swing: :func:`gait_frequency`,
  :func:`duty_factor`, :func:`phase_relations`, :func:`classify_gait`;
- foot clearance about 7 cm front, 4 cm rear; step length growing with speed:
  :func:`foot_clearance`, :func:`front_rear_mean`, :func:`step_length`;
- velocity tracking on a 0 -> 1 m/s ramp then 1 s at 1 m/s, five repeats:
  :func:`ramp_command`, :func:`mean_std_over_repeats`, :func:`tracking_stats`;
- trunk states at fixed commands: :func:`trunk_state_stats`,
  :func:`trunk_state_table`, :data:`PAPER_TRUNK_TABLE`.

Standard deviations are population ones (``ddof=0``, numpy's default).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

import math

import numpy as np

from synloco.keys import LEG_NAMES

# ---- leg pairs, named "A-B" after LEG_NAMES ---------------------------------
DIAGONAL_PAIRS = (("FR", "RL"), ("FL", "RR"))
LATERAL_PAIRS = (("FR", "RR"), ("FL", "RL"))  # same side
FRONT_REAR_PAIRS = (("FR", "FL"), ("RR", "RL"))  # same girdle
ADJACENT_PAIRS = FRONT_REAR_PAIRS + LATERAL_PAIRS
ALL_PAIRS = DIAGONAL_PAIRS + ADJACENT_PAIRS

# the pairs that move in phase in each two-beat gait; the other four are in antiphase
GAIT_IN_PHASE_PAIRS = {
    "trot": DIAGONAL_PAIRS,
    "pace": LATERAL_PAIRS,
    "bound": FRONT_REAR_PAIRS,
}

MIN_PHASE_S = 0.04  # contact or swing runs this short or shorter are chatter [s]

# ---- the paper's trunk-state table (SYNLOCO Sec. V, Table "Trunk states") ---
TRUNK_TABLE_COLUMNS = ("varying", 0.25, 0.5, 0.75, 1.0)  # forward command [m/s]
TRUNK_TABLE_ROWS = {
    "velocity_mean": "velocity mean (m/s)",
    "velocity_std": "velocity std (m/s)",
    "height_mean": "height mean (m)",
    "height_std": "height std (m)",
    "pitch_mean": "pitch mean (deg)",
    "pitch_std": "pitch std (deg)",
    "roll_mean": "roll mean (deg)",
    "roll_std": "roll std (deg)",
}
_NAN = float("nan")
PAPER_TRUNK_TABLE: Mapping[str, tuple[float, ...]] = {
    # values per TRUNK_TABLE_COLUMNS; the paper gives no velocity for "varying" ("/")
    "velocity_mean": (_NAN, 0.233, 0.472, 0.704, 0.874),
    "velocity_std": (_NAN, 0.014, 0.020, 0.033, 0.040),
    "height_mean": (0.317, 0.318, 0.319, 0.317, 0.316),
    "height_std": (0.005, 0.004, 0.005, 0.006, 0.007),
    "pitch_mean": (2.745, 1.872, 2.754, 2.622, 3.702),
    "pitch_std": (2.480, 0.666, 2.846, 7.082, 4.101),
    "roll_mean": (-0.050, 0.183, -0.162, -0.113, 0.059),
    "roll_std": (1.361, 1.371, 1.289, 1.192, 1.514),
}


# ---- input checks ------------------------------------------------------------
def _contacts(contacts, name: str = "contacts") -> np.ndarray:
    """``contacts`` as a (T, 4) bool array, or a ValueError."""
    arr = np.asarray(contacts)
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ValueError(f"{name} must have shape (T, 4) (legs FR, FL, RR, RL), got {arr.shape}")
    if arr.dtype != np.bool_:
        raise ValueError(f"{name} must be bool (True = foot on the ground), got dtype {arr.dtype}")
    return arr


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def _foot_z(foot_z, contacts: np.ndarray) -> np.ndarray:
    """Foot heights (T, 4) [m] from (T, 4) heights or (T, 4, 3) positions, matched to ``contacts``."""
    z = np.asarray(foot_z, dtype=np.float64)
    if z.ndim == 3 and z.shape[2] == 3:
        z = z[..., 2]
    if z.shape != contacts.shape:
        raise ValueError(
            f"foot_z must have shape (T, 4) or (T, 4, 3) with T = {contacts.shape[0]}, got {np.shape(foot_z)}"
        )
    return z


def _foot_xy(foot_xy, contacts: np.ndarray) -> np.ndarray:
    """Horizontal foot positions (T, 4, 2) [m] from (T, 4, 2) or (T, 4, 3), matched to ``contacts``."""
    xy = np.asarray(foot_xy, dtype=np.float64)
    if xy.ndim != 3 or xy.shape[:2] != contacts.shape or xy.shape[2] not in (2, 3):
        raise ValueError(
            f"foot_xy must have shape (T, 4, 2) or (T, 4, 3) with T = {contacts.shape[0]}, got {xy.shape}"
        )
    return xy[..., :2]


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Maximal runs of equal values of a 1-D bool array: (starts, stops, values), stop exclusive."""
    change = np.flatnonzero(mask[1:] != mask[:-1]) + 1
    starts = np.concatenate(([0], change))
    stops = np.concatenate((change, [mask.size]))
    return starts, stops, mask[starts]


def _complete_runs(mask: np.ndarray, value: bool) -> list[tuple[int, int]]:
    """(start, stop) of the runs equal to ``value`` that neither window edge cuts off."""
    starts, stops, values = _runs(mask)
    return [
        (int(a), int(b)) for a, b, v in zip(starts, stops, values) if v == value and a > 0 and b < mask.size
    ]


def _touchdowns(mask: np.ndarray) -> np.ndarray:
    """Indices of the first stance sample after a swing (False -> True) of a 1-D bool array."""
    return np.flatnonzero(~mask[:-1] & mask[1:]) + 1


# ---- gait -------------------------------------------------------------------------
def contacts_from_heights(foot_heights, threshold: float = 0.03) -> np.ndarray:
    """Feet in contact (T, 4) bool from world foot heights above the ground (T, 4) [m].

    ``threshold`` [m] is the height counted as contact (a foot's sphere radius
    plus a margin); prefer the env's ``foot_contact`` key where it is recorded.
    """
    heights = np.asarray(foot_heights, dtype=np.float64)
    if heights.ndim != 2 or heights.shape[1] != 4:
        raise ValueError(f"foot_heights must have shape (T, 4), got {heights.shape}")
    return heights < threshold


def _window_sum(x: np.ndarray, window: int) -> np.ndarray:
    """(T - window + 1, N) sums of ``window`` consecutive rows of a (T, N) array, in its dtype."""
    c = np.concatenate((np.zeros((1, x.shape[1]), x.dtype), np.cumsum(x, axis=0)))
    return c[window:] - c[:-window]


def debounce_contacts(contacts, dt: float, min_phase_s: float = MIN_PHASE_S) -> np.ndarray:
    """Contacts (T, 4) bool with stance or swing runs of at most ``min_phase_s`` [s] removed.

    A running majority (median) over ``2 m + 1`` samples, ``m = round(min_phase_s / dt)``,
    with the edge samples repeated: it removes isolated runs of ``m`` samples or
    fewer (contact chatter at touchdown, a sliding foot) and leaves the edges of
    longer runs in place. ``min_phase_s = 0`` returns the contacts unchanged.
    """
    arr = _contacts(contacts)
    m = int(round(float(min_phase_s) / _positive("dt", dt)))
    if m <= 0:
        return arr.copy()
    padded = np.pad(arr.astype(np.int64), ((m, m), (0, 0)), mode="edge")
    return _window_sum(padded, 2 * m + 1) > m


def gait_frequency(contacts, dt: float, min_phase_s: float = MIN_PHASE_S) -> float:
    """Stepping frequency [Hz] from touchdown-to-touchdown intervals of each foot.

    Contacts (T, 4) bool are first debounced (:func:`debounce_contacts`); each
    foot's frequency is ``(n - 1) / (t_last - t_first)`` over its ``n``
    touchdowns, and the result is the median over the feet with two touchdowns
    or more (so one foot dragging or chattering cannot move it). ``nan`` when
    no foot has two touchdowns (standing still). The paper's trot: about
    1.5 Hz (SYNLOCO Sec. V).
    """
    clean = debounce_contacts(contacts, dt, min_phase_s)
    freqs = []
    for leg in range(4):
        td = _touchdowns(clean[:, leg])
        if td.size >= 2:
            freqs.append((td.size - 1) / ((td[-1] - td[0]) * dt))
    return float(np.median(freqs)) if freqs else _NAN


def duty_factor(contacts) -> np.ndarray:
    """Fraction of time in stance per foot, (4,) in [0, 1], from contacts (T, 4) or (T, N, 4) bool.

    For a batch, the fraction is pooled over robots. The paper's gait has
    stance longer than swing, i.e. duty factor > 0.5 (SYNLOCO Sec. V).
    """
    arr = np.asarray(contacts)
    if arr.ndim not in (2, 3) or arr.shape[-1] != 4 or arr.shape[0] == 0:
        raise ValueError(f"contacts must have shape (T, 4) or (T, N, 4) with T > 0, got {arr.shape}")
    if arr.dtype != np.bool_:
        raise ValueError(f"contacts must be bool, got dtype {arr.dtype}")
    return arr.reshape(-1, 4).mean(axis=0)


@dataclass(frozen=True)
class PairPhase:
    """How two feet move relative to each other.

    agreement: fraction of steps in which both feet share the contact state, [0, 1].
    correlation: Pearson correlation of the two 0/1 contact signals, [-1, 1];
        ``nan`` if a foot never changes state.
    lag_cycles: phase by which the second foot lags the first, in cycles,
        wrapped to [-0.5, 0.5]: 0 in phase, +-0.5 in antiphase; ``nan`` if the
        gait frequency is unknown or the window is shorter than two cycles.
    """

    agreement: float
    correlation: float
    lag_cycles: float


@dataclass(frozen=True)
class PhaseRelations:
    """Inter-leg phase relations of a gait, keyed ``"FR-RL"`` etc. (see :data:`ALL_PAIRS`)."""

    pairs: Mapping[str, PairPhase]
    frequency_hz: float

    def _mean(self, pairs, field: str) -> float:
        return float(np.mean([getattr(self.pairs[f"{a}-{b}"], field) for a, b in pairs]))

    @property
    def diagonal_agreement(self) -> float:
        """Mean contact agreement of FR-RL and FL-RR: 1.0 for a trot."""
        return self._mean(DIAGONAL_PAIRS, "agreement")

    @property
    def adjacent_agreement(self) -> float:
        """Mean contact agreement of FR-FL, RR-RL, FR-RR, FL-RL: 0.0 for a trot with duty 0.5."""
        return self._mean(ADJACENT_PAIRS, "agreement")

    @property
    def diagonal_correlation(self) -> float:
        """Mean contact correlation of the diagonal pairs: +1 for a trot."""
        return self._mean(DIAGONAL_PAIRS, "correlation")

    @property
    def adjacent_correlation(self) -> float:
        """Mean contact correlation of the adjacent pairs: negative for a trot."""
        return self._mean(ADJACENT_PAIRS, "correlation")

    def as_dict(self) -> dict[str, float]:
        """Flat ``{"FR-RL/agreement": ..., "diagonal_agreement": ..., "frequency_hz": ...}`` for logging."""
        out = {
            f"{pair}/{f.name}": getattr(p, f.name) for pair, p in self.pairs.items() for f in fields(PairPhase)
        }
        out.update(
            diagonal_agreement=self.diagonal_agreement,
            adjacent_agreement=self.adjacent_agreement,
            diagonal_correlation=self.diagonal_correlation,
            adjacent_correlation=self.adjacent_correlation,
            frequency_hz=self.frequency_hz,
        )
        return out


def _lag_cycles(a: np.ndarray, b: np.ndarray, period_steps: int, dt: float, freq: float) -> float:
    """Lag of ``b`` behind ``a`` in cycles from the peak of their cross-covariance over one period."""
    a = a - a.mean()
    b = b - b.mean()
    t = a.size
    half = period_steps // 2
    lags = np.arange(-half, period_steps - half)
    cov = [np.mean(a[: t - k] * b[k:]) if k >= 0 else np.mean(a[-k:] * b[: t + k]) for k in lags]
    return float(lags[int(np.argmax(cov))] * dt * freq)


def phase_relations(contacts, dt: float, min_phase_s: float = MIN_PHASE_S) -> PhaseRelations:
    """Diagonal and adjacent synchrony of contacts (T, 4) bool sampled every ``dt`` [s].

    Agreement and correlation use the raw contacts; the lag uses the frequency
    of :func:`gait_frequency` (debounced) to bound the cross-correlation search
    to one cycle. The paper's trot: diagonal feet in phase, adjacent ones in
    antiphase (SYNLOCO Sec. V). Use :func:`contacts_from_heights` for foot
    heights.
    """
    arr = _contacts(contacts)
    dt = _positive("dt", dt)
    freq = gait_frequency(arr, dt, min_phase_s)
    period_steps = int(round(1.0 / (freq * dt))) if np.isfinite(freq) else 0
    signals = arr.astype(np.float64)
    pairs = {}
    for a, b in ALL_PAIRS:
        sa, sb = signals[:, LEG_NAMES.index(a)], signals[:, LEG_NAMES.index(b)]
        varying = sa.std() > 0 and sb.std() > 0
        corr = float(np.corrcoef(sa, sb)[0, 1]) if varying else _NAN
        lag = (
            _lag_cycles(sa, sb, period_steps, dt, freq)
            if varying and period_steps > 0 and arr.shape[0] >= 2 * period_steps
            else _NAN
        )
        pairs[f"{a}-{b}"] = PairPhase(agreement=float(np.mean(sa == sb)), correlation=corr, lag_cycles=lag)
    return PhaseRelations(pairs=pairs, frequency_hz=freq)


def classify_gait(relations: PhaseRelations, min_in_phase: float = 0.5, max_out_of_phase: float = 0.0) -> str:
    """``"trot"``, ``"pace"``, ``"bound"`` or ``"other"`` from contact correlations.

    A gait matches when its in-phase pairs (:data:`GAIT_IN_PHASE_PAIRS`) have a
    mean correlation of at least ``min_in_phase`` and each of the other four
    pairs one of at most ``max_out_of_phase``. Standing (no foot lifts) is
    ``"other"``.
    """
    for gait, in_phase in GAIT_IN_PHASE_PAIRS.items():
        names = {f"{a}-{b}" for a, b in in_phase}
        corr_in = [relations.pairs[n].correlation for n in names]
        corr_out = [p.correlation for n, p in relations.pairs.items() if n not in names]
        if np.mean(corr_in) >= min_in_phase and all(c <= max_out_of_phase for c in corr_out):
            return gait
    return "other"


def is_trot(relations: PhaseRelations, min_in_phase: float = 0.5, max_out_of_phase: float = 0.0) -> bool:
    """Whether diagonal feet move in phase and adjacent feet against each other (:func:`classify_gait`)."""
    return classify_gait(relations, min_in_phase, max_out_of_phase) == "trot"


# ---- feet ---------------------------------------------------------------------------
def foot_clearance(foot_z, contacts) -> np.ndarray:
    """Mean swing height per foot, (4,) [m]; ``nan`` for a foot without a complete swing.

    ``foot_z`` is (T, 4) foot heights [m] (world heights, or body-frame z), or
    (T, 4, 3) positions whose z is used. The reference: for every swing (a run
    of no contact that the window does not cut off), its peak height minus the
    mean height of that foot over all its stance samples; then the mean over
    that foot's swings. The paper's Go1: about 7 cm front and 4 cm rear, the
    same at every speed (SYNLOCO Sec. V, Fig. "foot trajectories").
    """
    arr = _contacts(contacts)
    z = _foot_z(foot_z, arr)
    out = np.full(4, _NAN)
    for leg in range(4):
        swings = _complete_runs(arr[:, leg], False)
        if not swings:
            continue
        stance_level = z[arr[:, leg], leg].mean()
        out[leg] = np.mean([z[a:b, leg].max() - stance_level for a, b in swings])
    return out


def planned_swing_contact(contacts, foot_des_x) -> np.ndarray:
    """Share of each foot's planned swing spent on the ground, (4,) in [0, 1]; ``nan`` without a plan.

    ``contacts`` (T, 4) bool, ``foot_des_x`` (T, 4) the planner baseline's forward foot
    positions in the body frame [m] (or (T, 4, 3) positions whose x is used). A planned
    foot swings where it moves forward relative to the trunk (central difference; the
    two end samples are left out). 0: the foot is off the ground whenever its plan swings.
    """
    arr = _contacts(contacts)
    x = np.asarray(foot_des_x, dtype=np.float64)
    x = x[..., 0] if x.ndim == 3 else x
    if x.shape != arr.shape:
        raise ValueError(f"foot_des_x must have the contacts' shape {arr.shape} (or that plus 3), got {x.shape}")
    out = np.full(4, _NAN)
    if len(x) < 3 or not np.isfinite(x).all():
        return out
    swing = x[2:] > x[:-2]
    on_ground = arr[1:-1]
    for leg in range(4):
        if swing[:, leg].any():
            out[leg] = float(on_ground[swing[:, leg], leg].mean())
    return out


def front_rear_mean(per_foot) -> tuple[float, float]:
    """(front, rear) means of a per-foot (4,) value: FR and FL, RR and RL, ignoring nan."""
    v = np.asarray(per_foot, dtype=np.float64)
    if v.shape != (4,):
        raise ValueError(f"per_foot must have shape (4,) (legs FR, FL, RR, RL), got {v.shape}")
    pair_mean = [float(np.mean(p[~np.isnan(p)])) if np.any(~np.isnan(p)) else _NAN for p in (v[:2], v[2:])]
    return pair_mean[0], pair_mean[1]


def step_length(foot_xy, contacts) -> np.ndarray:
    """Mean distance between consecutive touchdowns of the same foot (stride), (4,) [m].

    ``foot_xy`` is (T, 4, 2) world horizontal foot positions [m], or (T, 4, 3)
    whose x, y are used; a touchdown is the first contact sample after a swing.
    ``nan`` for a foot with fewer than two touchdowns. The paper: step length
    grows with speed (SYNLOCO Sec. V).
    """
    arr = _contacts(contacts)
    xy = _foot_xy(foot_xy, arr)
    out = np.full(4, _NAN)
    for leg in range(4):
        td = _touchdowns(arr[:, leg])
        if td.size >= 2:
            out[leg] = np.linalg.norm(np.diff(xy[td, leg], axis=0), axis=-1).mean()
    return out


def stance_slip(foot_xy, contacts) -> np.ndarray:
    """Mean horizontal drift of a stance foot from its touchdown point, (4,) [m].

    Per complete stance run: the largest distance of the foot from where it
    touched down; then the mean over runs. ``foot_xy`` as in :func:`step_length`.
    The paper: the stance foot stays fixed on the ground (SYNLOCO Sec. V).
    """
    arr = _contacts(contacts)
    xy = _foot_xy(foot_xy, arr)
    out = np.full(4, _NAN)
    for leg in range(4):
        stances = _complete_runs(arr[:, leg], True)
        if stances:
            out[leg] = np.mean(
                [np.linalg.norm(xy[a:b, leg] - xy[a, leg], axis=-1).max() for a, b in stances]
            )
    return out


# ---- trunk ---------------------------------------------------------------------------
def tracking_stats(velocity, command) -> dict[str, float]:
    """Velocity tracking of a (T,) or (T, N) velocity [m/s] against ``command`` [m/s].

    ``command`` is a number or an array broadcastable to ``velocity``. Pooled
    over time and robots: ``mean`` and ``std`` of the velocity, ``mae`` (mean
    absolute error) and ``rmse`` of velocity minus command.
    """
    v = np.asarray(velocity, dtype=np.float64)
    if v.ndim not in (1, 2) or v.size == 0:
        raise ValueError(f"velocity must have shape (T,) or (T, N) with T > 0, got {v.shape}")
    try:
        err = v - np.broadcast_to(np.asarray(command, dtype=np.float64), v.shape)
    except ValueError:
        raise ValueError(
            f"command of shape {np.shape(command)} does not broadcast to velocity {v.shape}"
        ) from None
    return {
        "mean": float(v.mean()),
        "std": float(v.std()),
        "mae": float(np.abs(err).mean()),
        "rmse": float(np.sqrt(np.mean(err**2))),
    }


NO_CYCLE = {"gain": _NAN, "offset": _NAN, "cycle_mae": _NAN, "wobble_std": _NAN}  # cycle_tracking without a window


def _window_mean(x: np.ndarray, window: int) -> np.ndarray:
    """(T - window + 1, N) means of ``window`` consecutive rows of a (T, N) array."""
    return _window_sum(x, window) / window


def cycle_tracking(velocity, command, window: int, valid=None) -> dict[str, float]:
    """Tracking split into what a gait cycle averages out and what it does not.

    ``velocity`` and ``command`` (T, N), ``window`` the steps of one gait cycle, ``valid``
    (T, N) bool (default all). Over the windows a robot is valid throughout: ``gain`` and
    ``offset`` of the least-squares line from the cycle-averaged command to the cycle-averaged
    velocity, ``cycle_mae`` the mean |averaged velocity - averaged command|, and ``wobble_std``
    the std of the velocity about its cycle average at the window's centre (the oscillation
    the gait itself makes, e.g. a trot's yaw at the step frequency). Nan where no window is valid.
    """
    v = np.asarray(velocity, dtype=np.float64)
    c = np.broadcast_to(np.asarray(command, dtype=np.float64), v.shape)
    if v.ndim != 2:
        raise ValueError(f"velocity must have shape (T, N), got {v.shape}")
    if window < 1:
        raise ValueError(f"window must be at least 1 step, got {window}")
    ok = np.ones(v.shape, bool) if valid is None else np.asarray(valid, bool)
    if v.shape[0] < window:
        return dict(NO_CYCLE)
    full = _window_mean(ok.astype(np.float64), window) == 1.0
    if not full.any():
        return dict(NO_CYCLE)
    va, ca = _window_mean(v, window)[full], _window_mean(c, window)[full]
    centre = window // 2
    wobble = v[centre:centre + full.shape[0]][full] - va
    gain, offset = np.polyfit(ca, va, 1) if np.ptp(ca) > 0 else (_NAN, float(va.mean() - ca.mean()))
    return {"gain": float(gain), "offset": float(offset), "cycle_mae": float(np.abs(va - ca).mean()),
            "wobble_std": float(wobble.std())}


def heading_change(yaw_rate, dt: float, valid=None) -> np.ndarray:
    """(N,) heading change [rad] of each robot: its yaw rate integrated over time.

    ``yaw_rate`` (T, N) [rad/s] is the trunk's angular velocity about its own z
    axis (body frame), sampled every ``dt`` [s]; ``valid`` (T, N) bool keeps only
    the samples that count (a robot's samples before its fall), None keeps all.
    Under a straight-ahead command the result is the drift off the course. A
    turn about the vertical reads cos(tilt) of its rate about the body z axis,
    so a trunk tilted by 10 deg (a slope) under-reads it by 1.5 %.
    """
    w = np.asarray(yaw_rate, dtype=np.float64)
    if w.ndim != 2:
        raise ValueError(f"yaw_rate must have shape (T, N), got {w.shape}")
    if valid is not None:
        valid = np.asarray(valid, dtype=bool)
        if valid.shape != w.shape:
            raise ValueError(f"valid has shape {valid.shape}, yaw_rate {w.shape}")
        w = np.where(valid, w, 0.0)
    return w.sum(axis=0) * float(dt)


def pitch_roll_from_gravity(projected_gravity) -> tuple[np.ndarray, np.ndarray]:
    """(pitch, roll) [rad] from the unit gravity vector in the body frame (..., 3).

    Body frame x forward, y left, z up; the trunk orientation is taken as
    ``R = Rz(yaw) Ry(pitch) Rx(roll)``, so ``g_b = R^T (0, 0, -1) =
    (sin p, -cos p sin r, -cos p cos r)``: pitch > 0 is nose down, roll > 0
    is the right side down. Yaw is not observable from gravity.
    """
    g = np.asarray(projected_gravity, dtype=np.float64)
    if g.ndim == 0 or g.shape[-1] != 3:
        raise ValueError(f"projected_gravity must have shape (..., 3), got {g.shape}")
    gx, gy, gz = g[..., 0], g[..., 1], g[..., 2]
    return np.arctan2(gx, np.hypot(gy, gz)), np.arctan2(-gy, -gz)


def pitch_roll_from_quat(quat_wxyz) -> tuple[np.ndarray, np.ndarray]:
    """(pitch, roll) [rad] of the ZYX Euler angles of unit quaternions (..., 4), w first (MuJoCo's order).

    Same convention as :func:`pitch_roll_from_gravity`.
    """
    q = np.asarray(quat_wxyz, dtype=np.float64)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"quat_wxyz must have shape (..., 4), got {q.shape}")
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    return pitch, roll


def trunk_state_stats(vel_x, height, pitch, roll) -> dict[str, float]:
    """Mean and std of the trunk states of SYNLOCO Sec. V, Table "Trunk states".

    Args:
        vel_x: forward velocity in the body frame [m/s], any shape, or None
            (the paper reports none under a varying command: nan).
        height: trunk height above the ground [m].
        pitch, roll: [rad] (e.g. from :func:`pitch_roll_from_gravity`).

    Returns:
        ``{"velocity_mean", "velocity_std" [m/s], "height_mean", "height_std" [m],
        "pitch_mean", "pitch_std", "roll_mean", "roll_std" [deg]}``, pooled over
        all samples (the keys of :data:`TRUNK_TABLE_ROWS`).
    """
    series = {
        "velocity": None if vel_x is None else np.asarray(vel_x, dtype=np.float64),
        "height": np.asarray(height, dtype=np.float64),
        "pitch": np.degrees(np.asarray(pitch, dtype=np.float64)),
        "roll": np.degrees(np.asarray(roll, dtype=np.float64)),
    }
    out = {}
    for name, x in series.items():
        if x is not None and x.size == 0:
            raise ValueError(f"{name} is empty")
        out[f"{name}_mean"] = _NAN if x is None else float(x.mean())
        out[f"{name}_std"] = _NAN if x is None else float(x.std())
    return out


def _column(label) -> str | float:
    """A results key as a :data:`TRUNK_TABLE_COLUMNS` entry: "varying" or a command in m/s."""
    if isinstance(label, str) and label.strip().lower() == "varying":
        return "varying"
    try:
        value = float(label)
    except (TypeError, ValueError):
        raise ValueError(f"trunk table column {label!r} is neither 'varying' nor a command in m/s") from None
    for col in TRUNK_TABLE_COLUMNS[1:]:
        if np.isclose(value, col):
            return col
    raise ValueError(f"trunk table column {label!r} is not one of {TRUNK_TABLE_COLUMNS}")


def trunk_state_table(results: Mapping[str | float, Mapping[str, float]]) -> dict[str, tuple[float, ...]]:
    """Our trunk states in the layout of :data:`PAPER_TRUNK_TABLE`.

    ``results`` maps a command label (``"varying"``, or 0.25, 0.5, 0.75, 1.0
    as numbers or strings) to :func:`trunk_state_stats`. Returns
    ``{row key: values per TRUNK_TABLE_COLUMNS}``, rows in the paper's order,
    nan for a missing column or entry.
    """
    by_column = {}
    for label, stats in results.items():
        col = _column(label)
        if col in by_column:
            raise ValueError(f"trunk table column {col!r} given twice")
        by_column[col] = stats
    unknown = {k for stats in results.values() for k in stats} - set(TRUNK_TABLE_ROWS)
    if unknown:
        raise ValueError(f"unknown trunk state keys {sorted(unknown)}; expected {list(TRUNK_TABLE_ROWS)}")
    return {
        row: tuple(float(by_column.get(col, {}).get(row, _NAN)) for col in TRUNK_TABLE_COLUMNS)
        for row in TRUNK_TABLE_ROWS
    }


# ---- protocol ------------------------------------------------------------------------
def survival_rate(terminated) -> float:
    """Fraction of robots never terminated, from terminated flags (T, N) bool (or (T,) for one robot)."""
    arr = np.asarray(terminated)
    if arr.dtype != np.bool_ or arr.ndim not in (1, 2) or arr.shape[0] == 0:
        raise ValueError(f"terminated must be bool of shape (T,) or (T, N) with T > 0, got {arr.dtype} {arr.shape}")
    return float(np.mean(~arr.reshape(arr.shape[0], -1).any(axis=0)))


GRAVITY = 9.81  # m/s^2


def cost_of_transport(specific_power, speed, alive=None) -> np.ndarray:
    """(N,) each robot's mechanical cost of transport: its mean joint power over its weight, divided by
    its mean speed, ``mean(P / (m g)) / mean(|v|)`` over its valid samples (nan without any).

    ``specific_power`` (T, N): sum over joints of ``|tau * qdot|`` over ``m g`` [m/s]; ``speed`` (T, N)
    horizontal trunk speed [m/s]; ``alive`` (T, N) bool, the valid samples (default: all).
    """
    p, v = np.asarray(specific_power, np.float64), np.asarray(speed, np.float64)
    if p.ndim != 2 or p.shape != v.shape:
        raise ValueError(f"specific_power and speed must both be (T, N), got {p.shape} and {v.shape}")
    ok = np.ones(p.shape, bool) if alive is None else np.asarray(alive, bool)
    n = ok.sum(0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, np.where(ok, p, 0).sum(0) / np.where(ok, v, 0).sum(0), np.nan)


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a rate from ``successes`` of ``n`` trials (default: 95 %): it stays in
    [0, 1] and is not empty at 0 or n successes, where the normal approximation fails."""
    if not (isinstance(n, (int, np.integer)) and n > 0 and 0 <= successes <= n):
        raise ValueError(f"need 0 <= successes <= n and n > 0 trials, got successes={successes!r}, n={n!r}")
    p, z2 = successes / n, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


PUSH_BINS = (0.0, 0.6, 1.2, 1.8, 2.6)  # |dv_xy| [m/s]; the training push reaches 1.8 sqrt(2) = 2.55


def falls_by_push(push_dv, fell, bins=PUSH_BINS) -> list[dict]:
    """Fall rate per bin of push size |dv_xy| (one push per robot): [{lo, hi, robots, fall_rate}].

    ``push_dv`` (N, 2) [m/s], ``fell`` (N,) bool; an empty bin has fall_rate nan.
    """
    dv, fell = np.asarray(push_dv, float), np.asarray(fell, bool)
    if dv.ndim != 2 or dv.shape[1] != 2 or fell.shape != dv.shape[:1]:
        raise ValueError(f"push_dv must be (N, 2) and fell (N,), got {dv.shape} and {fell.shape}")
    return _falls_in_bins(np.hypot(dv[:, 0], dv[:, 1]), fell, bins)


def _falls_in_bins(values: np.ndarray, fell: np.ndarray, bins) -> list[dict]:
    """Fall rate per bin [lo, hi) of ``values`` (N,): [{lo, hi, robots, fall_rate}], nan where empty."""
    out = []
    for lo, hi in zip(bins[:-1], bins[1:]):
        m = (values >= lo) & (values < hi)
        out.append({"lo": float(lo), "hi": float(hi), "robots": int(m.sum()),
                    "fall_rate": float(fell[m].mean()) if m.any() else float("nan")})
    return out


def planner_phase(state) -> np.ndarray:
    """Gait phase in [0, 1) of planner states ``state`` (..., 2): the clockwise angle of (o0, o1) from
    angle 0, over one turn. The SO(2) oscillator turns clockwise and its phase-0 state is the point of
    its cycle nearest angle 0 (``synloco.modules.oscillator``), so the phase is 0 at an episode's start
    and grows with time (by angle: the nearly circular cycle turns at a nearly steady rate)."""
    s = np.asarray(state, float)
    if s.shape[-1:] != (2,):
        raise ValueError(f"state must be (..., 2), got {s.shape}")
    return (-np.arctan2(s[..., 1], s[..., 0]) / (2 * np.pi)) % 1.0


PHASE_BINS = (0.0, 0.25, 0.5, 0.75, 1.0)  # quarters of the gait cycle


def falls_by_push_phase(phase, fell, bins=PHASE_BINS) -> list[dict]:
    """Fall rate per bin of the planner phase at the push (one push per robot): [{lo, hi, robots,
    fall_rate}]. ``phase`` (N,) in [0, 1) (:func:`planner_phase`), ``fell`` (N,) bool."""
    ph, fell = np.asarray(phase, float), np.asarray(fell, bool)
    if ph.ndim != 1 or fell.shape != ph.shape:
        raise ValueError(f"phase and fell must be (N,), got {ph.shape} and {fell.shape}")
    return _falls_in_bins(ph, fell, bins)


def push_to_fall_s(alive, push_row, dt: float) -> np.ndarray:
    """(N,) seconds from each robot's push to its fall, nan where it did not fall.

    ``alive`` (T, N) bool, False from a robot's first termination on; ``push_row`` (N,) the sample of
    each robot's push; ``dt`` [s] between samples. The fall is the first sample not alive, so a robot
    that falls within the push's own step reads ``0``, one that fell before its push a negative time.
    """
    a, row = np.asarray(alive, bool), np.asarray(push_row)
    if a.ndim != 2 or row.shape != a.shape[1:]:
        raise ValueError(f"alive must be (T, N) and push_row (N,), got {a.shape} and {row.shape}")
    fell = ~a.all(0)
    first_down = np.argmin(a, axis=0)
    return np.where(fell, (first_down - row) * float(dt), np.nan)


PUSH_DIRECTIONS = ("forward", "left", "backward", "right")  # 90 deg sectors of the push, centred on each


def falls_by_push_direction(push_dv, heading, fell) -> list[dict]:
    """Fall rate per direction of the push in the trunk's heading frame (one push per robot):
    [{direction, robots, fall_rate}], ``forward`` within 45 deg of the heading, ``left`` 45-135 deg
    counter-clockwise of it, and so on.

    ``push_dv`` (N, 2) world-frame dv_xy [m/s], ``heading`` (N,) the trunk's yaw at the push [rad],
    ``fell`` (N,) bool; an empty sector has fall_rate nan.
    """
    dv, yaw, fell = np.asarray(push_dv, float), np.asarray(heading, float), np.asarray(fell, bool)
    if dv.ndim != 2 or dv.shape[1] != 2 or yaw.shape != dv.shape[:1] or fell.shape != dv.shape[:1]:
        raise ValueError(f"push_dv must be (N, 2), heading and fell (N,), got {dv.shape}, {yaw.shape} "
                         f"and {fell.shape}")
    angle = np.angle(np.exp(1j * (np.arctan2(dv[:, 1], dv[:, 0]) - yaw)))  # (-pi, pi], 0 = straight ahead
    sector = np.floor((angle + np.pi / 4) / (np.pi / 2)).astype(int) % 4
    out = []
    for k, name in enumerate(PUSH_DIRECTIONS):
        m = sector == k
        out.append({"direction": name, "robots": int(m.sum()),
                    "fall_rate": float(fell[m].mean()) if m.any() else float("nan")})
    return out


def ramp_command(t, ramp_s: float, hold_s: float = 1.0, v_max: float = 1.0) -> np.ndarray:
    """Forward command [m/s] at times ``t`` [s] of the paper's tracking test (SYNLOCO Sec. V).

    0 before ``t = 0``, a linear ramp from 0 to ``v_max`` over ``ramp_s`` [s],
    ``v_max`` held for ``hold_s`` [s], then 0 (the test is over: stop). The
    paper gives the 0 -> 1 m/s ramp and the 1 s hold, not the ramp duration.
    """
    ramp_s = _positive("ramp_s", ramp_s)
    if not hold_s >= 0.0:
        raise ValueError(f"hold_s must be >= 0, got {hold_s!r}")
    t = np.asarray(t, dtype=np.float64)
    v = float(v_max) * np.clip(t / ramp_s, 0.0, 1.0)
    return np.where(t > ramp_s + hold_s, 0.0, v)


def mean_std_over_repeats(traces) -> tuple[np.ndarray, np.ndarray]:
    """(mean (T,), std (T,)) over the repeats of traces (R, T), e.g. five velocity runs."""
    arr = np.asarray(traces, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise ValueError(f"traces must have shape (R, T) with R > 0 repeats, got {arr.shape}")
    return arr.mean(axis=0), arr.std(axis=0)

"""Evaluation of SYNLOCO Sec. V (docs/paper_readings.md Sec. 7): metrics, figures and reports from the simulator's true state.

- :mod:`synloco.eval.metrics`: plain numpy functions of time-major arrays
  (gait frequency, duty factor, phase relations, clearance, step length,
  tracking and trunk-state statistics, the paper's trunk-state table).
- :mod:`synloco.eval.plots`: PNG figures (gait diagram, tracking, foot paths,
  learning curves), ``matplotlib.figure.Figure`` only.
- :mod:`synloco.eval.report`: Markdown and CSV reports beside the paper's numbers.

Examples:
    >>> import numpy as np
    >>> from synloco.eval import duty_factor, gait_frequency
    >>> phase = (np.arange(500)[:, None] * 0.02 * 1.5 + [0.0, 0.5, 0.5, 0.0]) % 1.0
    >>> contacts = phase < 0.6  # a 1.5 Hz trot, duty factor 0.6, at 50 Hz
    >>> round(gait_frequency(contacts, dt=0.02), 2), duty_factor(contacts).round(1).tolist()
    (1.5, [0.6, 0.6, 0.6, 0.6])
"""

from synloco.eval.metrics import (
    ADJACENT_PAIRS,
    DIAGONAL_PAIRS,
    PAPER_TRUNK_TABLE,
    TRUNK_TABLE_COLUMNS,
    TRUNK_TABLE_ROWS,
    PairPhase,
    PhaseRelations,
    classify_gait,
    contacts_from_heights,
    debounce_contacts,
    duty_factor,
    foot_clearance,
    front_rear_mean,
    gait_frequency,
    is_trot,
    mean_std_over_repeats,
    phase_relations,
    pitch_roll_from_gravity,
    pitch_roll_from_quat,
    planned_swing_contact,
    ramp_command,
    stance_slip,
    step_length,
    survival_rate,
    tracking_stats,
    trunk_state_stats,
    trunk_state_table,
)
from synloco.eval.plots import (
    plot_contact_pattern,
    plot_foot_path_3d,
    plot_foot_trajectories_xz,
    plot_learning_curves,
    plot_learning_panels,
    plot_velocity_tracking,
)
from synloco.eval.report import Section, markdown_table, write_report, write_trunk_table

__all__ = [
    "ADJACENT_PAIRS",
    "DIAGONAL_PAIRS",
    "PAPER_TRUNK_TABLE",
    "TRUNK_TABLE_COLUMNS",
    "TRUNK_TABLE_ROWS",
    "PairPhase",
    "PhaseRelations",
    "Section",
    "classify_gait",
    "contacts_from_heights",
    "debounce_contacts",
    "duty_factor",
    "foot_clearance",
    "front_rear_mean",
    "gait_frequency",
    "is_trot",
    "markdown_table",
    "mean_std_over_repeats",
    "phase_relations",
    "pitch_roll_from_gravity",
    "pitch_roll_from_quat",
    "planned_swing_contact",
    "plot_contact_pattern",
    "plot_foot_path_3d",
    "plot_foot_trajectories_xz",
    "plot_learning_curves",
    "plot_learning_panels",
    "plot_velocity_tracking",
    "ramp_command",
    "stance_slip",
    "step_length",
    "survival_rate",
    "tracking_stats",
    "trunk_state_stats",
    "trunk_state_table",
    "write_report",
    "write_trunk_table",
]

# No planner: q = q_default + scale * a, and no planner signal in the observation (no-CPG ablation).
enabled: false
weights: null
init: cloned

# Ablation: SYNLOCO rewards without the foot end position term (weight 0.3 -> 0).
# The term is still computed and logged under ("reward_terms", "foot_position").
defaults:
  - synloco
  - _self_

terms:
  foot_position: 0.0

# Ablation: SYNLOCO rewards without the foot air time term (weight 1.5 -> 0).
# The term is still computed and logged under ("reward_terms", "feet_air_time").
defaults:
  - synloco
  - _self_

terms:
  feet_air_time: 0.0

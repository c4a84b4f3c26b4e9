# The CPG planner with the behaviour-cloned weights (SYNLOCO Sec. III); weights: null = shipped file.
enabled: true
weights: null
init: cloned

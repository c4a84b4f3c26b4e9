# No phases: every value holds for the whole run as the config gives it (the paper's setting).
name: none
phases: []

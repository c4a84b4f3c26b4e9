# docs/paper_readings.md Sec. 6: when the mean tracking reward passes a threshold, pushes come more often and harder.
enabled: true
start_interval_s: 15.0
start_max_vel: 1.8
threshold: 0.7
interval_factor: 0.9
vel_step: 0.1
min_interval_s: 5.0
max_vel: 3.0

# The value of warning time: the defender learns each arrival's time and angle warning_time
# before it spawns (a long-range sensor). The list holds 0, T, 2T and 4T for both periods
# T = 2 (0, 2, 4, 8) and T = 8 (0, 8, 16, 32); the grid plays every warning time at both.
# warning_time 0 is the paper's game, the same trials as without the key.
name: warning-time
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [2, 8]}
defender: {strategy: earliest_breach, warning_time: [0, 2, 4, 8, 16, 32]}
run: {horizon: 1000, trials: 20, seed: 2023}
record: [trials, intruders]

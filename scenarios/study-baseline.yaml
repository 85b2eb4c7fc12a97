# Policy study: Earliest Breach as the paper plays it (idle run stops at the guaranteed radius),
# the reference every study policy is paired with (same seed: trial i meets the same arrivals).
name: study-baseline
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: earliest_breach}
run: {horizon: 10000, trials: 100, seed: 2023}
record: [trials]

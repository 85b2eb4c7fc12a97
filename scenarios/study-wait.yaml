# Policy study, policy 1 (where to wait): Earliest Breach whose idle run stops at idle_radius,
# swept from the centre to the capture circle (52/7 = 7.43) for T = 1..15.
name: study-wait
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: earliest_breach, idle_stop: radius, idle_radius: [0, 1, 2, 3, 4, 5, 6, 7]}
run: {horizon: 10000, trials: 100, seed: 2023}
record: [trials]

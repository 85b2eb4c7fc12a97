# Policy study, policy 2 (declining): Earliest Breach that engages only captures ending within
# decline_threshold of the decision, for T = 1..15 (an infinite threshold is Earliest Breach).
name: study-decline
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: declining, decline_threshold: [7, 8, 9, 10, 11, 12, 14, 16]}
run: {horizon: 10000, trials: 100, seed: 2023}
record: [trials]

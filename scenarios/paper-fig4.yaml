# Paper Fig. 4: capture fraction versus game duration, T = 2, horizon 1e4,
# 100 trials, w in {0, 0.25, 0.5, 0.75, 1} (w=0 Earliest Breach, w=1 Nearest Agent).
name: paper-fig4
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: weighted_distance, weight: [0, 0.25, 0.5, 0.75, 1]}
run: {horizon: 10000, trials: 100, seed: 2023}
record: [trials, intruders]

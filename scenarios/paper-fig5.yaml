# Paper Fig. 5: capture fraction versus period T = 1..15 for the five weights,
# 100 trials, horizon 1e4 (plotted with the Lemma 1/2 lower bound).
name: paper-fig5
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: weighted_distance, weight: [0, 0.25, 0.5, 0.75, 1]}
run: {horizon: 10000, trials: 100, seed: 2023}
record: [trials]

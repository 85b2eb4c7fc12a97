# Hypothesis for the strategy differences of the paper's Figs. 4-5: under Algorithm 2
# as written (decide after captures), the capturable set after a capture almost never
# holds two intruders on the paper's parameters, so all weights coincide. Here the
# defender also re-decides at every arrival while approaching a target
# (defender.replan: arrival), next to the faithful rule, same arrivals.
name: paper-replan-hypothesis
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: weighted_distance, weight: [0, 0.25, 0.5, 0.75, 1], replan: [capture, arrival]}
run: {horizon: 2000, trials: 10, seed: 2023}
record: [trials]

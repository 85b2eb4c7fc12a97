# Hypothesis for the strategy orderings of the paper's Figs. 4-5: Omega_cap
# evaluated by Eq. (7)'s interval |theta_A - theta_D| <= theta_max(r_D, r_A) as well as the planner
# (defender.capturable_set: interval), so the strategies rank another candidate set. Same seed
# and horizon as paper-replan-hypothesis, whose cells are the solver's side of every pair
# (trial i meets the same arrivals in both scenarios; the first 5 of its 10 trials pair).
name: paper-interval-hypothesis
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8]}
defender: {strategy: weighted_distance, weight: [0, 0.25, 0.5, 0.75, 1], replan: [capture, arrival], capturable_set: interval}
run: {horizon: 2000, trials: 5, seed: 2023}   # about 15 min on the loaded 2-core machine
record: [trials]

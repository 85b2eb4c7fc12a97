# The quick start (make demo): the paper's game (r_T=4, rho_A=1, rho_T=5, nu=0.75),
# one intruder every 2 time units, a Weighted Distance defender.
name: quickstart
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: weighted_distance, weight: 0.25}
run: {horizon: 1000, trials: 10, seed: 2023}
record: [trials, intruders, defender_path, intruder_path]   # the paths: for `tdsim replay` / `animate`

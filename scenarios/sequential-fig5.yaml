# The sequential-arrivals paper's Fig. 5 (Pourghorban, Dorothy, Shishika, Von Moll, Maity, CDC 2022):
# one intruder at a time, the next at a uniform angle the instant the last one ends; 100 trials of
# 200 arrivals. The paper's defender: engage if capturable, else return to the centre, which with
# one intruder at a time is Earliest Breach with the idle run going on to the centre.
# The horizon only bounds the trial: 200 games end long before it (each lasts at most ~18).
name: sequential-fig5
game: {target_radius: 5, sensing_radius: 1, tsr_width: 10, speed_ratio: 0.8}
arrivals: {process: sequential, count: 200}
defender: {strategy: earliest_breach, idle_stop: center, planner: [safe, eq8]}
run: {horizon: 10000, trials: 100, seed: 2022}
record: [trials, intruders]

# Intruders that plan for the next one: at each inevitable capture the intruder is taken at the point of
# its Apollonius circle that makes the defender's earliest capture of the next arrival latest (lure),
# against the paper's farthest point (the default), at two periods.
name: intruders-lure
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [8, 15]}
defender: {strategy: earliest_breach}
intruders: {capture_point: [farthest, lure], capture_candidates: 64}
run: {horizon: 600, trials: 20, seed: 2025}
record: [trials, intruders]

# The sensing-safe planner against the paper's Eq. (8) as written (the physics
# decides what happens when an Eq. (8) path is sensed early), Earliest Breach and
# Nearest Agent, T = 1..15.
name: paper-planner-ablation
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: [earliest_breach, nearest_agent], planner: [safe, eq8]}
run: {horizon: 2000, trials: 20, seed: 2023}
record: [trials]

# Paper section VI-A (ROS experiment): 10 intruders, T = 2, a 20-time-unit game,
# Nearest Agent and Earliest Breach on the same arrivals (trial 0 of both cells
# draws the same angles), with the defender's path and the event log recorded.
name: paper-robot
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: [nearest_agent, earliest_breach]}
run: {horizon: 20, trials: 1, seed: 6}
record: [trials, intruders, defender_path, events]

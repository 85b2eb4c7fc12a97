# Teams of 2 to 4 defenders, pair against intersect contact rule: the same trials played
# with each contact decided by that pair's Apollonius circle, and with the intersection of the discs
# of every defender the intruder senses. Paired by trial (one seed): the difference pair - intersect
# is what the intersection rule changes. Periods where choices crowd (T = 1..8).
name: team-intersect
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 6, 8]}
defender: {strategy: weighted_distance, weight: 0.25}
team:
  size: [2, 3, 4]
  assignment: optimal
  contact: [pair, intersect]
run: {horizon: 1000, trials: 10, seed: 2023}
record: [trials]

# Teams of defenders against periodic intruders: capture fraction against the period T = 1..15
# for teams of 1, 2, 3 and 4 defenders (a ring on the guaranteed radius, each returning to its
# station when idle), both assignment rules. A team of one starts at the centre (the paper's game).
name: team-periodic
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: weighted_distance, weight: 0.25}
team:
  size: [1, 2, 3, 4]
  assignment: [independent, optimal]
  contact: pair
run: {horizon: 2000, trials: 20, seed: 2023}
record: [trials]

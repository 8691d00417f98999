# Blocks World Hard: the same domain with long horizons (optimal plans up to 60 steps).
family_split: seen
generator: pipeline.generators.blocksworld:generate
labeler: bw-optimal
sizes: {min: 3, max: 24}
task_types: [stack, unstack, reorder]
# Ours (the paper says only that problems are sampled, B.3.1): half the draws put the goal 1..max random block
# moves from the initial state (at most 2 * max steps). Uniform states of many blocks almost never give short
# plans, and few blocks have few short problems up to renaming, so the short bins ran dry.
generator_args:
  goal_moves: {share: 0.5, max: 8}
# 6:2:1:1 over 0-10, 10-20, 20-30 and 30+ (B.3.1): sample.bins and sample.train_ratio; 30+ holds up to 60.
length: {max: 60}

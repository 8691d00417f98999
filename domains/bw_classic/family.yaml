# Blocks World Classic: stack, unstack and reorder tasks with short plans.
family_split: seen
generator: pipeline.generators.blocksworld:generate
labeler: bw-optimal
# 3-8 blocks gives optimal lengths of about 2-20 steps, bunched in the middle.
sizes: {min: 3, max: 8}
task_types: [stack, unstack, reorder]
# Ours (the paper says only that problems are sampled, B.3.1): half the draws put the goal 1..max random block
# moves from the initial state (at most 2 * max steps). Uniform states of many blocks almost never give short
# plans, and few blocks have few short problems up to renaming, so the short bins ran dry. max 7, not 5 (ours):
# at 7-8 blocks only reorder tasks give many distinct 10-step problems (stack and unstack have one a shape of
# towers, most of them duplicates or benchmark renamings), uniform ones are mostly longer and 5 moves rarely make
# 10 steps, so experiment=paper's length-10 bin ran 51 short; with max 6 still 18 short (seed 0), with 7 it fills.
generator_args:
  goal_moves: {share: 0.5, max: 7}
# Optimal lengths roughly normal over 0-20, 20 included (B.3.1, B.2.1): narrow quota bins, one even length each
# (every move is two actions), the last closed ([18, 20] holds 18 and 20); weights 100 * exp(-(x - 10)^2 / 32)
# at the bin's lengths (a normal of mean 10 and sd 4; length 0, a goal that already holds, gets none).
# Problems are labelled by the paper's intervals: 0-10 and 10-20 (which holds 20).
length:
  max: 20
  bins: [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20]
  closed: true
  train_ratio: [0, 14, 32, 61, 88, 100, 88, 61, 32, 18]
  eval_ratio: [0, 14, 32, 61, 88, 100, 88, 61, 32, 18]   # the held-out 10% (eval loss) as the training data
  labels: [0, 10, 20]

# Blocks World Classic: stack, unstack and reorder tasks with short plans.
family_split: seen
generator: pipeline.generators.blocksworld:generate
labeler: bw-optimal
# 3-8 blocks gives optimal lengths of about 2-20 steps, bunched in the middle.
sizes: {min: 3, max: 8}
task_types: [stack, unstack, reorder]
length: {max: 20, bins: [0, 10, 20], train_ratio: [1, 1]}

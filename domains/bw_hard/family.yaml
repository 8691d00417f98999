# Blocks World Hard: the same domain with long horizons (optimal plans up to 60 steps).
family_split: seen
generator: pipeline.generators.blocksworld:generate
labeler: bw-optimal
sizes: {min: 3, max: 24}
task_types: [stack, unstack, reorder]
length: {max: 60}

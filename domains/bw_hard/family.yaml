# Blocks World Hard: the same domain with long horizons (optimal plans up to 60 steps).
split: seen
generator: pipeline.generators.blocksworld:generate
optimal_solver: bw-optimal
sizes: {min: 3, max: 24}
task_types: [stack, unstack, reorder]
length: {max: 60}

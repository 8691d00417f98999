# Blocks World Align: blocksworld plus orientations and a rotate action.
family_split: seen
generator: pipeline.generators.blocksworld:generate_align
labeler: bw-optimal
sizes: {min: 2, max: 20}
task_types: [stack, unstack, reorder]
length: {max: 60}

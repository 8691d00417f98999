# BabyAI's single-room levels through minigrid's own level classes (pipeline/worlds/babyai.py): the
# instruction tree gives the subgoals.
kind: grid
family_split: seen
generator: pipeline.worlds.babyai:generate_level
sizes: {min: 8, max: 8}          # BabyAI's local levels are one 8x8 room
task_types: [GoToLocal, PickupLoc, PutNextLocal]

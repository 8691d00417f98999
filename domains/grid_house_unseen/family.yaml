# Evaluation only: houses whose target objects (plant, towel) and one room type (bathroom) no seen grid family
# trains on (the paper's Val Unseen holds out scenes; ours holds out classes too, as grid_unseen does for rooms).
kind: grid
family_split: unseen
generator: pipeline.worlds.houses:generate_house
sizes: {min: 12, max: 16}
task_types: [goto, pickup, put, open]
vocabulary:
  rooms: [bathroom, living room, kitchen]
  objects: [plant, towel]

# Evaluation only: object classes (plant, towel) and a room type (bathroom) no seen grid family trains on.
kind: grid
family_split: unseen
generator: pipeline.worlds.houses:generate_house
sizes: {min: 7, max: 8}
task_types: [goto, pickup]
vocabulary:
  rooms: [bathroom, living room]
  objects: [plant, towel]

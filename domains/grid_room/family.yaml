# One room on MiniGrid (R2C's low-level planning, pipeline/kinds/grid/): go to an object, or pick it up.
kind: grid
family_split: seen
generator: pipeline.worlds.houses:generate_house
sizes: {min: 7, max: 8}          # the room's side in cells, walls included (5-6 cells of floor across)
task_types: [goto, pickup]
# plant and towel are held out for grid_unseen (unseen object classes).
vocabulary:
  objects: [apple, mug, book, plate, laptop, pillow, ball, box]

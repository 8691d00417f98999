# Houses of several rooms on MiniGrid, joined by open, closed and locked doors (keys in the house).
kind: grid
family_split: seen
generator: pipeline.worlds.houses:generate_house
sizes: {min: 12, max: 16}        # the house's side in cells: two to four rooms
task_types: [goto, pickup, put, open]
vocabulary:
  rooms: [kitchen, bedroom, office, living room, corridor]   # bathroom held out for grid_unseen
  objects: [apple, mug, book, plate, laptop, pillow, ball, box]

# Object and room search after OrionNav in houses that need a map: 25 to 32 cells a side, 6 to 11 rooms whose types
# repeat (two kitchens, three bedrooms), joined by doors (locked doors are unlocked: the agent opens none), furniture
# and small objects that follow their room's type (pipeline/kinds/scene/scenarios.py: FURNISHING, ROOM_AREA; ours).
# The scenarios of Table I/II (A, B, C) and both settings of §V-C (prebuilt, scratch).
kind: scene
family_split: seen
generator: pipeline.kinds.scene.scenarios:make_scene_episode
sizes: {min: 25, max: 32}        # the house's side in cells
task_types: [A, B, C, prebuilt, scratch]   # see scenarios.py

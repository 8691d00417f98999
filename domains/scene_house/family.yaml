# Object and room search after OrionNav in the grid kind's houses: two to four rooms joined by doors (locked doors
# are unlocked: the agent opens none), furniture and small objects by room-type priors. The four scenarios of §V.
kind: scene
family_split: seen
generator: pipeline.kinds.scene.scenarios:make_scene_episode
sizes: {min: 12, max: 16}        # the house's side in cells
task_types: [A, B, C, D]         # A short-range, B long-range, C room navigation, D dynamic (see scenarios.py)

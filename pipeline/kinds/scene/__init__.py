"""The scene-graph object search task kind (OrionNav on MiniGrid): the task kind is registered here."""

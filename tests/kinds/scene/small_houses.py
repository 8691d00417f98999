"""The small houses most scene tests play in: 12-16 cells of the grid kind's rooms and furnishing (a few rooms, fast
to explore), not the scene kind's default houses (25-32 cells, 6-11 rooms: tests/kinds/scene/test_scenarios.py)."""

from pipeline.worlds.houses import FURNISHING, ROOM_AREA

SMALL = {"room_area": ROOM_AREA, "furnishing": FURNISHING}

"""Why a scene episode failed: OrionNav's Fig. 7 categories in our terms (the episode gives one a failure; the
report counts them). The paper's: SLAM and odometry errors, exploration that never reached the target's area,
segmentation errors, navigation (a collision) and planner failures; ours has an exact pose, so no localization."""

from __future__ import annotations

FAILURE_CAUSES = {
    "exploration": "the target was never in view",
    "perception": "in view, but never mapped as a true instance of its class",
    "labelling": "the room was seen, but no room of the graph carries its type",
    "navigation": "the last command could not be carried out (no path)",
    "planner": "the target was in the map, the planner did not get there",
    "unfinished": "the target was in the map, the exploration did not finish in time (Frontier-Search)",
    "no labels": "a room query for a row without room labels (Frontier-Search)",
}

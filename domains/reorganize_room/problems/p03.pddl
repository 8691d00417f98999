; Made by pipeline.generators.household:reorganize_room(random.Random(3), size=8, task_type='mixed').
; Optimal plan: 19 steps (Fast Downward, A* with LM-cut).
(define (problem reorganize-room-8-b7088eac)
  (:domain reorganize-room)
  (:objects
    clipboard cups napkins belts pillow brushes forks snackpacks - thing
    storagebox letterbox - container
    buffet-table standing-desk console-table counter-table - furniture)
  (:init
    (hand-empty)
    (on-furniture pillow console-table)
    (on brushes pillow)
    (on-furniture letterbox console-table)
    (on forks letterbox)
    (on-furniture belts buffet-table)
    (on-furniture storagebox standing-desk)
    (clear brushes)
    (clear forks)
    (clear belts)
    (clear storagebox)
    (closed letterbox)
    (closed storagebox)
    (in clipboard letterbox)
    (in cups letterbox)
    (in napkins letterbox)
    (in snackpacks letterbox))
  (:goal (and
      (in clipboard storagebox)
      (on-furniture cups counter-table)
      (in napkins storagebox)
      (on-furniture belts standing-desk)
      (on-furniture pillow standing-desk)
      (in brushes storagebox)
      (in forks storagebox)
      (on-furniture snackpacks console-table)
      (closed storagebox))))

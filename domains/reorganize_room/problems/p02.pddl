; Made by pipeline.generators.household:reorganize_room(random.Random(2), size=5, task_type='pack').
; Optimal plan: 12 steps (Fast Downward, A* with LM-cut).
(define (problem reorganize-room-5-9b920c7d)
  (:domain reorganize-room)
  (:objects
    forks razors pillows mugs albums - thing
    shoebox box - container
    blueprint-table side-table exhibit-table - furniture)
  (:init
    (hand-empty)
    (on-furniture albums blueprint-table)
    (on-furniture razors side-table)
    (on forks razors)
    (on-furniture mugs side-table)
    (on pillows mugs)
    (clear albums)
    (clear forks)
    (clear pillows)
    (on-furniture shoebox exhibit-table)
    (on-furniture box blueprint-table)
    (open shoebox)
    (open box))
  (:goal (and
      (in forks shoebox)
      (in razors box)
      (in pillows shoebox)
      (in mugs shoebox)
      (in albums box)
      (closed shoebox)
      (closed box))))

; Made by pipeline.generators.household:reorganize_room(random.Random(1), size=4, task_type='tidy').
; Optimal plan: 9 steps (Fast Downward, A* with LM-cut).
(define (problem reorganize-room-4-0faaf83e)
  (:domain reorganize-room)
  (:objects
    detergent magazine magazines candle - thing
    badgebox - container
    blueprint-table side-table square-table - furniture)
  (:init
    (hand-empty)
    (on-furniture magazines square-table)
    (on-furniture candle side-table)
    (on-furniture badgebox side-table)
    (clear magazines)
    (clear candle)
    (clear badgebox)
    (closed badgebox)
    (in detergent badgebox)
    (in magazine badgebox))
  (:goal (and
      (on-furniture detergent side-table)
      (on-furniture magazine blueprint-table)
      (on-furniture magazines blueprint-table)
      (on-furniture candle square-table))))

; Made by pipeline.generators.household:prepare_experiment(random.Random(1), size=3, task_type='fetch').
; Optimal plan: 6 steps (Fast Downward, A* with LM-cut).
(define (problem prepare-experiment-3-345ac31d)
  (:domain prepare-experiment)
  (:objects
    goggles acidbottle capsule samplebags - equipment
    specimen-table experiment-bench inspection-table - furniture)
  (:init
    (hand-empty)
    (on-furniture acidbottle experiment-bench)
    (on-furniture capsule experiment-bench)
    (on goggles capsule)
    (on-furniture samplebags inspection-table)
    (clear acidbottle)
    (clear goggles)
    (clear samplebags))
  (:goal (and
      (on-furniture goggles specimen-table)
      (on-furniture capsule specimen-table)
      (on-furniture acidbottle specimen-table))))

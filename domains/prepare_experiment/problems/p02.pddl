; Made by pipeline.generators.household:prepare_experiment(random.Random(3), size=5, task_type='arrange').
; Optimal plan: 10 steps (Fast Downward, A* with LM-cut).
(define (problem prepare-experiment-5-ba71dcb2)
  (:domain prepare-experiment)
  (:objects
    samplebox filters pouch testbox goggles - equipment
    lab-bench specimen-table experiment-bench - furniture)
  (:init
    (hand-empty)
    (on-furniture testbox experiment-bench)
    (on filters testbox)
    (on goggles filters)
    (on-furniture pouch specimen-table)
    (on-furniture samplebox experiment-bench)
    (clear goggles)
    (clear pouch)
    (clear samplebox))
  (:goal (and
      (on-furniture pouch lab-bench)
      (on filters pouch)
      (on-furniture goggles lab-bench)
      (on samplebox goggles)
      (on-furniture testbox lab-bench))))

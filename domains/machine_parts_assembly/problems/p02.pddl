; Made by pipeline.generators.household:machine_parts_assembly(random.Random(2), size=6, task_type='multi').
; Optimal plan: 12 steps (Fast Downward, A* with LM-cut).
(define (problem machine-parts-assembly-6-41c1c38e)
  (:domain machine-parts-assembly)
  (:objects
    seals pallet toolbits ingot wrenches crate - part
    molds valves - item
    packing-table utility-table assembly-table sorting-table - furniture)
  (:init
    (hand-empty)
    (on-furniture valves sorting-table)
    (on molds valves)
    (on crate molds)
    (on ingot crate)
    (on seals ingot)
    (on-furniture toolbits assembly-table)
    (on pallet toolbits)
    (on wrenches pallet)
    (clear seals)
    (clear wrenches)
    (base-part seals packing-table)
    (next-part seals pallet)
    (next-part pallet toolbits)
    (base-part ingot utility-table)
    (next-part ingot wrenches)
    (next-part wrenches crate))
  (:goal (and
      (assembled seals)
      (assembled pallet)
      (assembled toolbits)
      (assembled ingot)
      (assembled wrenches)
      (assembled crate))))

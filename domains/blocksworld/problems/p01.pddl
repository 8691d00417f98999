; Three blocks: reverse a tower.
(define (problem bw-p01)
  (:domain blocksworld)
  (:objects a b c)
  (:init (on-table c) (on b c) (on a b) (clear a) (arm-empty))
  (:goal (and (on c b) (on b a))))

; Six blocks: reorder a tower and a pair into two new towers.
(define (problem bw-p03)
  (:domain blocksworld)
  (:objects a b c d e f)
  (:init (on-table a) (on b a) (on c b) (on d c) (clear d)
         (on-table e) (on f e) (clear f) (arm-empty))
  (:goal (and (on a f) (on f c) (on d b) (on b e))))

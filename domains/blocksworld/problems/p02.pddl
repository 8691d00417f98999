; Four blocks: two towers become one.
(define (problem bw-p02)
  (:domain blocksworld)
  (:objects a b c d)
  (:init (on-table a) (on b a) (clear b) (on-table c) (on d c) (clear d) (arm-empty))
  (:goal (and (on a b) (on b c) (on c d))))

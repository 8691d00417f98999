; Blocksworld with orientations (the paper's BW Align), written to be correct:
; a block faces north, east, south or west; only a held block can be turned,
; one quarter turn at a time, and turning it changes nothing else.
; (The LLM-written version in the paper's B.6 lets `rotate` fire without the
; block's current orientation, never deletes the old one, and mixes a robot
; and table argument into every action.)
(define (domain bw-align)
  (:requirements :strips :typing)
  (:types block orientation)
  (:constants north east south west - orientation)
  (:predicates (clear ?x - block) (on-table ?x - block) (arm-empty) (holding ?x - block)
               (on ?x - block ?y - block)
               (facing ?x - block ?o - orientation)
               (quarter-turn ?from - orientation ?to - orientation))

  (:action pick-up
    :parameters (?x - block)
    :precondition (and (clear ?x) (on-table ?x) (arm-empty))
    :effect (and (holding ?x) (not (clear ?x)) (not (on-table ?x)) (not (arm-empty))))

  (:action put-down
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (clear ?x) (arm-empty) (on-table ?x) (not (holding ?x))))

  (:action stack
    :parameters (?x - block ?y - block)
    :precondition (and (clear ?y) (holding ?x))
    :effect (and (arm-empty) (clear ?x) (on ?x ?y) (not (clear ?y)) (not (holding ?x))))

  (:action unstack
    :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (arm-empty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (on ?x ?y)) (not (arm-empty))))

  (:action rotate
    :parameters (?x - block ?from - orientation ?to - orientation)
    :precondition (and (holding ?x) (facing ?x ?from) (quarter-turn ?from ?to))
    :effect (and (facing ?x ?to) (not (facing ?x ?from)))))

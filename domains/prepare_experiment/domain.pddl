; Prepare Experiment (PLAN2EVOLVE unseen task): a robot with one gripper fetches
; laboratory equipment from the lab furniture it is stored on (possibly under
; other equipment) and sets it up on the experiment platform, standing on the
; platform or stacked on other equipment. Blocksworld's four operators, with the
; piece of furniture an item is taken from or put on; every furniture is in reach.
;   (on-furniture ?e ?f)  ?e stands directly on the surface of furniture ?f
;   (on ?e ?d)            ?e is stacked on equipment ?d
;   (clear ?e)            nothing is on ?e and it is not held
(define (domain prepare-experiment)
  (:requirements :strips :typing)
  (:types equipment furniture)
  (:predicates
    (hand-empty)
    (holding ?e - equipment)
    (on-furniture ?e - equipment ?f - furniture)
    (on ?e - equipment ?d - equipment)
    (clear ?e - equipment))

  (:action pick-up
    :parameters (?e - equipment ?f - furniture)
    :precondition (and (on-furniture ?e ?f) (clear ?e) (hand-empty))
    :effect (and (holding ?e)
                 (not (on-furniture ?e ?f)) (not (clear ?e)) (not (hand-empty))))

  (:action put-down
    :parameters (?e - equipment ?f - furniture)
    :precondition (holding ?e)
    :effect (and (on-furniture ?e ?f) (clear ?e) (hand-empty)
                 (not (holding ?e))))

  (:action stack
    :parameters (?e - equipment ?d - equipment)
    :precondition (and (holding ?e) (clear ?d))
    :effect (and (on ?e ?d) (clear ?e) (hand-empty)
                 (not (holding ?e)) (not (clear ?d))))

  (:action unstack
    :parameters (?e - equipment ?d - equipment)
    :precondition (and (on ?e ?d) (clear ?e) (hand-empty))
    :effect (and (holding ?e) (clear ?d)
                 (not (on ?e ?d)) (not (clear ?e)) (not (hand-empty)))))

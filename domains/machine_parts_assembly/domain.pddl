; Machine Parts Assembly (PLAN2EVOLVE unseen task): a robot with one gripper
; collects machining parts piled with other stock on factory furniture
; (blocksworld style) and assembles each product at its assembly station in the
; required order: the base part first, then every part right after its
; predecessor. Every furniture is in reach; assembled parts stay in the product.
;   (on-furniture ?x ?f)  ?x stands directly on the surface of furniture ?f
;   (on ?x ?y)            ?x is stacked on ?y
;   (clear ?x)            nothing is on ?x and it is not held
;   (base-part ?p ?f)     static: ?p is the first part of the product built at station ?f
;   (next-part ?a ?b)     static: part ?b is assembled right after part ?a
;   (mounted ?p ?f)       ?p is assembled into the product at station ?f
;   (assembled ?p)        ?p is assembled
(define (domain machine-parts-assembly)
  (:requirements :strips :typing)
  (:types item furniture - object
          part - item)
  (:predicates
    (hand-empty)
    (holding ?x - item)
    (on-furniture ?x - item ?f - furniture)
    (on ?x - item ?y - item)
    (clear ?x - item)
    (base-part ?p - part ?f - furniture)
    (next-part ?a - part ?b - part)
    (mounted ?p - part ?f - furniture)
    (assembled ?p - part))

  (:action pick-up
    :parameters (?x - item ?f - furniture)
    :precondition (and (on-furniture ?x ?f) (clear ?x) (hand-empty))
    :effect (and (holding ?x)
                 (not (on-furniture ?x ?f)) (not (clear ?x)) (not (hand-empty))))

  (:action put-down
    :parameters (?x - item ?f - furniture)
    :precondition (holding ?x)
    :effect (and (on-furniture ?x ?f) (clear ?x) (hand-empty)
                 (not (holding ?x))))

  (:action stack
    :parameters (?x - item ?y - item)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (on ?x ?y) (clear ?x) (hand-empty)
                 (not (holding ?x)) (not (clear ?y))))

  (:action unstack
    :parameters (?x - item ?y - item)
    :precondition (and (on ?x ?y) (clear ?x) (hand-empty))
    :effect (and (holding ?x) (clear ?y)
                 (not (on ?x ?y)) (not (clear ?x)) (not (hand-empty))))

  (:action assemble-base
    :parameters (?p - part ?f - furniture)
    :precondition (and (holding ?p) (base-part ?p ?f))
    :effect (and (mounted ?p ?f) (assembled ?p) (hand-empty)
                 (not (holding ?p))))

  (:action assemble
    :parameters (?p - part ?prev - part ?f - furniture)
    :precondition (and (holding ?p) (next-part ?prev ?p) (mounted ?prev ?f))
    :effect (and (mounted ?p ?f) (assembled ?p) (hand-empty)
                 (not (holding ?p)))))

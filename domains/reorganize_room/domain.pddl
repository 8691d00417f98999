; Reorganize Room (PLAN2EVOLVE unseen task): a robot with one gripper collects
; household items (possibly piled on one another, blocksworld style), puts them
; at their designated furniture and packs some of them into containers, which it
; closes. Every furniture is in reach.
;   (on-furniture ?x ?f)  ?x stands directly on the surface of furniture ?f
;   (on ?x ?y)            ?x is stacked on ?y
;   (clear ?x)            nothing is on ?x, it is not held and, if a container, it is closed
;   (in ?t ?c)            ?t is packed in container ?c (and moves with it)
;   (open ?c) (closed ?c) the container's lid: only a clear, closed container can be
;                         opened, picked up or stacked on; only an open one packed or unpacked
(define (domain reorganize-room)
  (:requirements :strips :typing)
  (:types item furniture - object
          thing container - item)
  (:predicates
    (hand-empty)
    (holding ?x - item)
    (on-furniture ?x - item ?f - furniture)
    (on ?x - item ?y - item)
    (clear ?x - item)
    (in ?t - thing ?c - container)
    (open ?c - container)
    (closed ?c - container))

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

  (:action open-container
    :parameters (?c - container)
    :precondition (and (closed ?c) (clear ?c) (hand-empty))
    :effect (and (open ?c) (not (closed ?c)) (not (clear ?c))))

  (:action close-container
    :parameters (?c - container)
    :precondition (and (open ?c) (hand-empty))
    :effect (and (closed ?c) (clear ?c) (not (open ?c))))

  (:action pack
    :parameters (?t - thing ?c - container)
    :precondition (and (holding ?t) (open ?c))
    :effect (and (in ?t ?c) (hand-empty) (not (holding ?t))))

  (:action unpack
    :parameters (?t - thing ?c - container)
    :precondition (and (in ?t ?c) (open ?c) (hand-empty))
    :effect (and (holding ?t) (not (in ?t ?c)) (not (hand-empty)))))

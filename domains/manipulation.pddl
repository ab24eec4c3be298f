; mimic's tabletop domain: one action per key primitive a person demonstrates (Jia et al.).
; `idle` has no action (it only separates segments); `move` carries the arm and only records it.
; Types mirror the object catalog's flags (domains/objects.yaml):
;   graspable            graspable, not a container, nothing to pour   (apple, banana, toy-train)
;   pourable             graspable, holds a liquid behind a cap         (black-bottle, blue-bottle)
;   carrier              graspable container                            (plastic-box, paper-box, cup)
;   receptacle           fixed container                                (plate, bowl, basket, tray)
;   hand, surface        a person's hand (human-hand) and the table; both take things. (Not named
;                        `human-hand`: a type and an object may not share a name in most planners.)
; The static predicates (container, is-hand, is-surface) repeat what the types say, because a
; precondition or a conditional effect can test a predicate but not a type.
(define (domain manipulation)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions :equality
                 :conditional-effects)
  (:types
    thing - object
    graspable fixture - thing
    pourable carrier - graspable
    receptacle hand surface - fixture)

  (:predicates
    (handempty)                              ; the gripper holds nothing
    (arm-moved)                              ; the arm travelled between segments
    (holding ?o - graspable)                 ; the gripper holds ?o
    (ontable ?o - thing)                     ; ?o stands on the table, free to be picked or pushed
    (in ?o - thing ?c - thing)               ; ?o is in / on the container ?c
    (at-hand ?o - thing ?h - thing)          ; ?o was handed to the person's hand ?h
    (reachable ?o - thing)                   ; the arm can reach ?o
    (opened ?o - pourable)                   ; its cap is off
    (closed ?o - pourable)                   ; its cap is on
    (poured ?o - pourable ?c - thing)        ; ?o was poured into ?c
    (pushed ?o - thing)                      ; ?o was pushed along the table
    (container ?c - thing)                   ; static: things can go into / onto ?c
    (is-hand ?h - thing)                     ; static: ?h is a person's hand
    (is-surface ?s - thing))                 ; static: ?s is the table

  ; Carry the arm to the next segment. Nothing requires (arm-moved): it only records the travel, so
  ; the action has an effect (several planners refuse an action whose effect is empty).
  (:action move
    :parameters ()
    :precondition (and)
    :effect (arm-moved))

  ; Grasp ?o from the table (not from inside a box, not from the person).
  (:action pick
    :parameters (?o - graspable)
    :precondition (and (handempty) (ontable ?o) (reachable ?o))
    :effect (and (holding ?o) (not (handempty)) (not (ontable ?o))))

  ; Put the held ?o down on the table, into a container, or into the person's hand; not into a
  ; container that is itself inside ?o.
  (:action place
    :parameters (?o - graspable ?dest - thing)
    :precondition (and (holding ?o) (container ?dest) (reachable ?dest) (not (= ?o ?dest))
                       (not (in ?dest ?o)))
    :effect (and (not (holding ?o)) (handempty)
                 (when (is-surface ?dest) (ontable ?o))
                 (when (is-hand ?dest) (and (at-hand ?o ?dest) (not (reachable ?o))))
                 (when (and (not (is-surface ?dest)) (not (is-hand ?dest))) (in ?o ?dest))))

  ; Slide ?o along the table: away (?dest is the table) or over to the person's hand. A box has walls,
  ; so nothing is pushed into it.
  (:action push
    :parameters (?o - thing ?dest - thing)
    :precondition (and (handempty) (ontable ?o) (reachable ?o) (reachable ?dest) (not (= ?o ?dest))
                       (or (is-surface ?dest) (is-hand ?dest)))
    :effect (and (pushed ?o)
                 (when (is-hand ?dest) (and (at-hand ?o ?dest) (not (ontable ?o)) (not (reachable ?o))))))

  ; Pour the held vessel ?o into the container ?dest (not onto the table, not into a hand).
  (:action tilt
    :parameters (?o - pourable ?dest - thing)
    :precondition (and (holding ?o) (container ?dest) (reachable ?dest) (not (= ?o ?dest))
                       (not (is-surface ?dest)) (not (is-hand ?dest)))
    :effect (poured ?o ?dest))

  ; Unscrew the cap of the bottle ?o standing on the table.
  (:action rotate
    :parameters (?o - pourable)
    :precondition (and (handempty) (ontable ?o) (reachable ?o) (closed ?o))
    :effect (and (opened ?o) (not (closed ?o)))))

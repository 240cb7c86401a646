(define
  (domain m)
  (:requirements :strips :typing :durative-actions)
  (:types j)
  (:predicates (p ?x - j) (q ?x - j) (r ?x - j) (g) (popf-never))
  (:durative-action
    a
    :parameters
    (?x - j)
    :duration
    (= ?duration 1)
    :condition
    (and (at start (r ?x)))
    :effect
    (and (at start (not (p ?x))) (at start (not (r ?x))) (at end (g))))
  (:durative-action
    popf-known-p
    :parameters
    (?x - j)
    :duration
    (= ?duration 1)
    :condition
    (at start (popf-never))
    :effect
    (and (at start (popf-never)) (at end (p ?x))))
  (:durative-action
    popf-known-r
    :parameters
    (?x - j)
    :duration
    (= ?duration 1)
    :condition
    (at start (popf-never))
    :effect
    (and (at start (popf-never)) (at end (r ?x)))))

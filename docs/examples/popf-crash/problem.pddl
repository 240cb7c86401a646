(define (problem m1) (:domain m) (:objects o - j)
  (:init (r o) ) (:goal (g)))

;; relay run's planar test cell (tests/data/run_planar*.toml): two planar arms, one item, four
;; places. Every predicate is geometric there ([pddl.geometric]), so :init lists nothing: the
;; facts come from the scene.
(define (problem run-planar)
  (:domain movo_lrmate-grocery-setup)
  (:objects
    left right - arm
    o - grocery_item
    p_a p_b p_m p_c - position)
  (:init)
  (:goal (and (grocery_item_at_pos p_b o))))

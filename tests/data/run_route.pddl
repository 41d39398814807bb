;; relay run's route-rule test cell (tests/data/run_route.toml): r5 alone in the task layer;
;; the other arms serve only in relays. Every predicate is geometric, so :init lists nothing.
(define (problem run-route)
  (:domain movo_lrmate-grocery-setup)
  (:objects
    r5 - arm
    o - grocery_item
    p_s p_g - position)
  (:init)
  (:goal (and (grocery_item_at_pos p_g o))))

;; relay run's un-clutter test cell (tests/data/run_clutter.toml): two planar arms, item o and
;; box b, six places. Every predicate is geometric there, so :init lists nothing.
(define (problem run-clutter)
  (:domain movo_lrmate-grocery-setup)
  (:objects
    left right - arm
    o b - grocery_item
    p_a p_k p_b p_m p_x p_y - position)
  (:init)
  (:goal (and (grocery_item_at_pos p_b o))))

;; Two pasta orders, two arms, one boiler (one basket at a time), two pans: the problem of
;; ../../../shared/pddl/kitchen/problem-two-orders.pddl on kitchen.toml's geometry. The
;; geometric facts (reachable, item_at, place_empty) are not written here: relay run computes
;; them from the cell.

(define (problem kitchen-two-orders)
  (:domain kitchen-geo)

  (:objects
    arm1 arm2 - arm
    order1 order2 - order
    boiler1 - boiler
    rack1 rack2 pastad burner1 burner2 shelf1 shelf2 serve1 serve2 - place
    basket1 basket2 - basket
    pan1 pan2 - pan)

  (:init
    (arm_free arm1)
    (arm_free arm2)
    (pasta_dispenser_free)
    (sauce_dispenser_free)
    (boiler_free boiler1)
    (pan_free pan1)
    (pan_free pan2)

    (pasta_pending order1) (boil_pending order1) (sauce_pending order1)
    (heat_pending order1)  (flip_pending order1)
    (pasta_pending order2) (boil_pending order2) (sauce_pending order2)
    (heat_pending order2)  (flip_pending order2)

    (basket_of basket1 order1) (basket_of basket2 order2)
    (rack_of rack1 basket1) (rack_of rack2 basket2)
    (pasta_spot pastad)
    (sauce_spot burner1) (sauce_spot burner2)
    (serve_spot serve1 order1) (serve_spot serve2 order2))

  (:goal (and (served order1) (served order2)))
)

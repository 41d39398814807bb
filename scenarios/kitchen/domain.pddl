;; Kitchen domain with geometry (temporal, PDDL 2.1 durative actions), for `relay run`.
;;
;; This is ../../../shared/pddl/kitchen/domain.pddl (two arms cook pasta orders: dispense
;; pasta -> basket to the boiler -> boil; dispense sauce into a pan -> heat; combine -> flip ->
;; serve; the same resources and the same durations) extended with the thesis's chapter-5
;; geometry, so that the cell's layout decides which arm can do what:
;;   * places (`place`, the boiler one of them) where items (`item`: baskets and pans) stand;
;;   * geometric predicates, computed by relay run from the cell and never written by hand:
;;     (reachable ?l ?a)  arm ?a can grasp an item standing at place ?l,
;;     (item_at ?l ?i)    item ?i stands at place ?l,
;;     (place_empty ?l)   nothing stands at place ?l;
;;   * static facts tying items and places to orders (which basket, which rack, where to serve).
;; Every arm action carries one item from where it stands to a place (relay run's `carry`
;; motion): dispense_pasta the order's basket from its rack to the pasta dispenser,
;; move_to_boiler from there into the boiler, dispense_sauce a pan from its shelf onto a burner
;; under the sauce dispenser, combine the basket out of the boiler back onto its rack (the
;; pasta tipped into the pan on the way is not modelled as geometry), flip the pan up and back
;; onto its burner, serve the pan to the order's serving spot. boil and heat_sauce need no arm.

(define (domain kitchen-geo)
  (:requirements :strips :typing :durative-actions)

  (:types arm order item place - object
          basket pan - item
          boiler - place)

  (:predicates
    ;; resources
    (arm_free ?a - arm)
    (pasta_dispenser_free)
    (sauce_dispenser_free)
    (boiler_free ?b - boiler)
    (pan_free ?p - pan)
    ;; per-order progress
    (pasta_pending ?o - order)
    (pasta_in_basket ?o - order)
    (basket_in_boiler ?o - order ?b - boiler)
    (boil_pending ?o - order)
    (pasta_boiled ?o - order)
    (sauce_pending ?o - order)
    (sauce_in_pan ?o - order ?p - pan)
    (heat_pending ?o - order)
    (sauce_heated ?o - order)
    (dish_in_pan ?o - order ?p - pan)
    (flip_pending ?o - order)
    (flipped ?o - order)
    (served ?o - order)
    ;; geometry (computed from the cell by relay run)
    (reachable ?l - place ?a - arm)
    (item_at ?l - place ?i - item)
    (place_empty ?l - place)
    ;; static
    (basket_of ?k - basket ?o - order)
    (rack_of ?l - place ?k - basket)
    (pasta_spot ?l - place)
    (sauce_spot ?l - place)
    (serve_spot ?l - place ?o - order)
  )

  (:durative-action dispense_pasta
    :parameters (?a - arm ?o - order ?k - basket ?from ?to - place)
    :duration (= ?duration 2)
    :condition (and (at start (arm_free ?a))
                    (at start (pasta_dispenser_free))
                    (at start (pasta_pending ?o))
                    (at start (basket_of ?k ?o))
                    (at start (item_at ?from ?k))
                    (at start (pasta_spot ?to))
                    (at start (place_empty ?to))
                    (at start (reachable ?from ?a))
                    (at start (reachable ?to ?a)))
    :effect (and (at start (not (arm_free ?a)))
                 (at start (not (pasta_dispenser_free)))
                 (at start (not (pasta_pending ?o)))
                 (at start (not (item_at ?from ?k)))
                 (at start (not (place_empty ?to)))
                 (at end (arm_free ?a))
                 (at end (pasta_dispenser_free))
                 (at end (pasta_in_basket ?o))
                 (at end (item_at ?to ?k))
                 (at end (place_empty ?from))))

  (:durative-action move_to_boiler
    :parameters (?a - arm ?o - order ?k - basket ?from - place ?b - boiler)
    :duration (= ?duration 3)
    :condition (and (at start (arm_free ?a))
                    (at start (pasta_in_basket ?o))
                    (at start (boiler_free ?b))
                    (at start (basket_of ?k ?o))
                    (at start (item_at ?from ?k))
                    (at start (reachable ?from ?a))
                    (at start (reachable ?b ?a)))
    :effect (and (at start (not (arm_free ?a)))
                 (at start (not (pasta_in_basket ?o)))
                 (at start (not (boiler_free ?b)))
                 (at start (not (item_at ?from ?k)))
                 (at start (not (place_empty ?b)))
                 (at end (arm_free ?a))
                 (at end (basket_in_boiler ?o ?b))
                 (at end (item_at ?b ?k))
                 (at end (place_empty ?from))))

  ;; The boiler works on its own; the basket must stay in it throughout.
  (:durative-action boil
    :parameters (?o - order ?b - boiler)
    :duration (= ?duration 8)
    :condition (and (at start (boil_pending ?o))
                    (at start (basket_in_boiler ?o ?b))
                    (over all (basket_in_boiler ?o ?b)))
    :effect (and (at start (not (boil_pending ?o)))
                 (at end (pasta_boiled ?o))))

  (:durative-action dispense_sauce
    :parameters (?a - arm ?o - order ?p - pan ?from ?to - place)
    :duration (= ?duration 2)
    :condition (and (at start (arm_free ?a))
                    (at start (sauce_dispenser_free))
                    (at start (pan_free ?p))
                    (at start (sauce_pending ?o))
                    (at start (item_at ?from ?p))
                    (at start (sauce_spot ?to))
                    (at start (place_empty ?to))
                    (at start (reachable ?from ?a))
                    (at start (reachable ?to ?a)))
    :effect (and (at start (not (arm_free ?a)))
                 (at start (not (sauce_dispenser_free)))
                 (at start (not (pan_free ?p)))
                 (at start (not (sauce_pending ?o)))
                 (at start (not (item_at ?from ?p)))
                 (at start (not (place_empty ?to)))
                 (at end (arm_free ?a))
                 (at end (sauce_dispenser_free))
                 (at end (sauce_in_pan ?o ?p))
                 (at end (item_at ?to ?p))
                 (at end (place_empty ?from))))

  ;; The stove heats the pan on its own; the sauce must stay in the pan.
  (:durative-action heat_sauce
    :parameters (?o - order ?p - pan)
    :duration (= ?duration 5)
    :condition (and (at start (heat_pending ?o))
                    (at start (sauce_in_pan ?o ?p))
                    (over all (sauce_in_pan ?o ?p)))
    :effect (and (at start (not (heat_pending ?o)))
                 (at end (sauce_heated ?o))))

  ;; The arm lifts the basket out of the boiler (freeing it at the end), tips the pasta into
  ;; the pan with the heated sauce and puts the basket back on its rack.
  (:durative-action combine
    :parameters (?a - arm ?o - order ?k - basket ?b - boiler ?p - pan ?l - place)
    :duration (= ?duration 2)
    :condition (and (at start (arm_free ?a))
                    (at start (pasta_boiled ?o))
                    (at start (sauce_heated ?o))
                    (at start (basket_in_boiler ?o ?b))
                    (at start (sauce_in_pan ?o ?p))
                    (over all (sauce_in_pan ?o ?p))
                    (at start (basket_of ?k ?o))
                    (at start (rack_of ?l ?k))
                    (at start (item_at ?b ?k))
                    (at start (place_empty ?l))
                    (at start (reachable ?b ?a))
                    (at start (reachable ?l ?a)))
    :effect (and (at start (not (arm_free ?a)))
                 (at start (not (basket_in_boiler ?o ?b)))
                 (at start (not (item_at ?b ?k)))
                 (at start (not (place_empty ?l)))
                 (at end (boiler_free ?b))
                 (at end (place_empty ?b))
                 (at end (item_at ?l ?k))
                 (at end (not (sauce_in_pan ?o ?p)))
                 (at end (dish_in_pan ?o ?p))
                 (at end (arm_free ?a))))

  (:durative-action flip
    :parameters (?a - arm ?o - order ?p - pan ?l - place)
    :duration (= ?duration 1)
    :condition (and (at start (arm_free ?a))
                    (at start (flip_pending ?o))
                    (at start (dish_in_pan ?o ?p))
                    (over all (dish_in_pan ?o ?p))
                    (at start (item_at ?l ?p))
                    (at start (reachable ?l ?a)))
    :effect (and (at start (not (arm_free ?a)))
                 (at start (not (flip_pending ?o)))
                 (at end (flipped ?o))
                 (at end (arm_free ?a))))

  (:durative-action serve
    :parameters (?a - arm ?o - order ?p - pan ?from ?to - place)
    :duration (= ?duration 2)
    :condition (and (at start (arm_free ?a))
                    (at start (flipped ?o))
                    (at start (dish_in_pan ?o ?p))
                    (at start (item_at ?from ?p))
                    (at start (serve_spot ?to ?o))
                    (at start (place_empty ?to))
                    (at start (reachable ?from ?a))
                    (at start (reachable ?to ?a)))
    :effect (and (at start (not (arm_free ?a)))
                 (at start (not (dish_in_pan ?o ?p)))
                 (at start (not (item_at ?from ?p)))
                 (at start (not (place_empty ?to)))
                 (at end (pan_free ?p))
                 (at end (served ?o))
                 (at end (arm_free ?a))
                 (at end (item_at ?to ?p))
                 (at end (place_empty ?from))))
)

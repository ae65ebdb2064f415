# HS19 §6.1-6.2 on generated scooters: the analysis (given part labels, primitive abstraction,
# constrained mean-shift, the learned handle model), then the semantic parameters of HS19 §3
# changed by percentages, singly and combined, each propagated (lp, YK14 Eq. 4 / HS19 Eq. 6) and
# deformed (arap). The bindings name the handles the analysis learns on scooters
# (cohandle inspect-handles out/hs19-scooters lists them): the front wheel's cylinder radius, the
# extent along z (forward) of the seat's top and of the deck's top. docs/applications.md.
version: 1
name: hs19-scooters
seed: 1
collection: { generate: scooters, count: 16, seed: 1 }
stages:
  segment:     { plugin: given-labels }
  abstract:    { plugin: primitive-fit }
  cluster:     { plugin: constrained-mean-shift }
  propagate:   { plugin: lp }
  propagation: { constraints: ranges }
  deform:      { plugin: arap }
semantic:
  front-wheel.radius: "wheel-front:radial r"
  seat.length: "seat:+y sz"
  body.length: "body:+y sz"
tasks:
  - semantic: { shape: scooter-03, set: { front-wheel.radius: "+34%" } }
  - semantic: { shape: scooter-03, set: { seat.length: "+11%" } }
  - semantic: { shape: scooter-03, set: { body.length: "+15%" } }
  - semantic: { shape: scooter-03, set: { front-wheel.radius: "+34%", seat.length: "+11%", body.length: "+15%" } }
  - co-deform: { shape: scooter-03, handle: "wheel-front:radial", set: { r: "+20%" } }
  # HS19 §3: the seat of scooter-05 replaced by the most similar seat of the collection
  - reconstruct: { shape: scooter-05, segment: seat }
output: { segments: false }

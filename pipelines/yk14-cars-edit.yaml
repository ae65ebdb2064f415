# YK14 §4.4 on 19 generated cars: the analysis of yk14-cars.yaml (but one box for the whole body,
# without split_components, so that the body's faces are the edited handles), then an edit of the
# front-left wheel's radius (+20 %) propagated by SQP (YK14 Eq. 4), a style transfer of another car toward
# the collection (Eq. 6), and a free-form edit: the body's top, seen from the side, redrawn rising
# toward the front by 3 % of its length (docs/deformation.md, "Silhouette edits"). Each task writes
# edits/<task>-<shape>/edit_plan.json, and the fem deformer applies it to the model: deformed.obj
# and deform.json beside the plan.
version: 1
name: yk14-cars-edit
seed: 1
collection: { generate: cars, count: 19, seed: 1 }
stages:
  segment:     { plugin: given-labels }
  abstract:    { plugin: primitive-fit, params: { coverage: 0.9 } }
  seeds:       { distance_factor: 0.1 }
  cluster:     { plugin: constrained-mean-shift }
  learn:       { translation_std: 0.05, rotation_std_deg: 10, scale_std: 0.05, family_threshold: 0.9 }
  propagate:   { plugin: lp }
  propagation: { constraints: on, soft_sigmas: 3, lambda: 1 }
  deform:      { plugin: fem }
tasks:
  - edit: { shape: car-03, handle: "wheel-front-left:radial", set: { r: "+20%" } }
  - alter: { shape: car-05 }
  - edit: { shape: car-03, handle: "body:+y", silhouette: { view: side, points: [[0, 0], [1, 0.03]] } }
output: { segments: false }

# The demo, a short tour of the editing applications (docs/applications.md): a generated family
# of cars, segmented by their part labels, abstracted into primitives, clustered, the handle model
# learned (YK14 §4); then
#   0. one edit: the front-left wheel of car-03 20 % larger, propagated to the other handles by lp
#      (YK14 Eq. 4) and applied to the model by the arap deformer (YK14 §5);
#   1. one co-deformation: the body of car-03 10 % longer, carried to every car (YK14 Fig. 17);
#   2. one style transfer: car-05 moved toward the statistics of the Kenney cars (YK14 Eq. 6,
#      Fig. 18), whose handle model a run of pipelines/kenney-cars.yaml into out/kenney-cars learned.
# scripts/demo runs both from the repository's root. By hand:
#   build/bin/cohandle run pipelines/kenney-cars.yaml --out out/kenney-cars
#   build/bin/cohandle run pipelines/demo.yaml
# then cohandle inspect-handles and cohandle inspect-edit on out/demo; the edited models are
# edits/<task>-<model>/deformed.obj.
version: 1
name: demo
seed: 1
collection: { generate: cars, count: 12, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
  cluster:   { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
  deform:    { plugin: arap }
tasks:
  - edit: { shape: car-03, handle: "wheel-front-left:radial", set: { r: "+20%" } }
  - co-deform: { shape: car-03, handle: "body:+y", set: { sz: "+10%" } }
  - style-transfer: { shape: car-05, target: { run: out/kenney-cars } }
output:
  segments: true   # one mesh per segment of each shape, under segments/<shape>/
  format: obj

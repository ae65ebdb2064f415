# The demo: a generated family of cars, segmented by their part labels, abstracted into
# primitives, clustered, the handle model learned (YK14 §4), then one edit — the front-left wheel
# 20 % larger on car-03 — propagated to the other handles by SQP (YK14 Eq. 4) and applied to the
# model by the fem deformer (YK14 §5).
# Run with: build/bin/cohandle run pipelines/demo.yaml; then cohandle inspect-handles and
# cohandle inspect-edit on its output; the edited model is edits/0-car-03/deformed.obj.
version: 1
name: demo
seed: 1
collection: { generate: cars, count: 12, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
  cluster:   { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
  deform:    { plugin: fem }
tasks:
  - edit: { shape: car-03, handle: "wheel-front-left:radial", set: { r: "+20%" } }
output:
  segments: true   # one mesh per segment of each shape, under segments/<shape>/
  format: obj

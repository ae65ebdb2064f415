# The demo: a generated family of cars, segmented by their part labels, abstracted into
# primitives, clustered, and the handle model learned (YK14 §4).
# Run with: build/bin/cohandle run pipelines/demo.yaml; then cohandle inspect-handles on its output.
version: 1
name: demo
seed: 1
collection: { generate: cars, count: 12, seed: 1 }
stages:
  segment:  { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster:  { plugin: constrained-mean-shift }
output:
  segments: true   # one mesh per segment of each shape, under segments/<shape>/
  format: obj

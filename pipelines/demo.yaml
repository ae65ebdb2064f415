# The demo: a generated family of cars, segmented by their part labels.
# Run with: build/bin/cohandle run pipelines/demo.yaml
version: 1
name: demo
seed: 1
collection: { generate: cars, count: 12, seed: 1 }
stages:
  segment: { plugin: given-labels }
output:
  segments: true   # one mesh per segment of each shape, under segments/<shape>/
  format: obj

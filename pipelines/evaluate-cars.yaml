# Accuracy against ground truth (docs/applications.md): cohandle evaluate pipelines/evaluate-cars.yaml
# edits every one of 20 generated cars (the coupled parameter of evaluation_edits, +20 %), once
# propagated by lp and once with no propagation, deforms both with arap, and scores each by the
# symmetric Chamfer distance to the generator's rebuild (the parameter changed, its coupled
# parameters at their conditional mean). scripts/bench editing prints the figures.
version: 1
name: evaluate-cars
seed: 1
collection: { generate: cars, count: 20, seed: 1 }
stages:
  segment:     { plugin: given-labels }
  abstract:    { plugin: primitive-fit }
  cluster:     { plugin: constrained-mean-shift }
  propagate:   { plugin: lp }
  propagation: { constraints: ranges }
  deform:      { plugin: arap }
output: { segments: false }

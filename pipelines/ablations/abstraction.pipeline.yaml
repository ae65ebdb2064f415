# The pipeline that abstraction.yaml varies: YK14's analysis of a small generated collection
# with the swept abstractor's default parameters.
# It runs alone too: cohandle run pipelines/ablations/abstraction.pipeline.yaml
version: 1
name: abstraction
seed: 1
collection: { generate: cars, count: 8, seed: 1 }
stages:
  segment:  { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster:  { plugin: constrained-mean-shift }
output: { segments: false }

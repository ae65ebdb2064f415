# The pipeline that deformers.yaml varies: 12 generated cars learned as in the demo, three edits
# on two models propagated by sqp, each applied by the swept deformer.
# It runs alone too: cohandle run pipelines/ablations/deformers.pipeline.yaml
version: 1
name: deformers
seed: 1
collection: { generate: cars, count: 12, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
  cluster:   { plugin: constrained-mean-shift }
  propagate: { plugin: sqp }
  deform:    { plugin: fem }
tasks:
  - edit: { shape: car-03, handle: "wheel-front-left:radial", set: { r: "+20%" } }
  - edit: { shape: car-03, handle: "body:+x", set: { sz: "+10%" } }
  - edit: { shape: car-01, handle: "wheel-back-left:radial", set: { r: "-15%" } }
output: { segments: false }

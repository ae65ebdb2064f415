# The pipeline that propagation.yaml varies: 12 generated cars learned as in the demo, then six
# tasks (four edits on four models, two alters, YK14 Eq. 4 and Eq. 6) propagated by the swept
# solver. No deform stage: the ablation times the propagation alone.
# It runs alone too: cohandle run pipelines/ablations/propagation.pipeline.yaml
version: 1
name: propagation
seed: 1
collection: { generate: cars, count: 12, seed: 1 }
stages:
  segment:     { plugin: given-labels }
  abstract:    { plugin: primitive-fit }
  cluster:     { plugin: constrained-mean-shift }
  propagate:   { plugin: sqp }
  propagation: { constraints: on, soft_sigmas: 3, lambda: 1 }
tasks:
  - edit: { shape: car-03, handle: "wheel-front-left:radial", set: { r: "+20%" } }
  - edit: { shape: car-01, handle: "wheel-back-left:radial", set: { r: "-15%" } }
  - edit: { shape: car-07, handle: "body:+x", set: { sz: "+10%" } }
  - edit: { shape: car-09, handle: "housing-front-left:-x", set: { sy: "+10%" } }
  - alter: { shape: car-05 }
  - alter: { shape: car-10 }
output: { segments: false }

version: 1
name: p
collection: { generate: cars, count: 4 }
stages:
  segment: { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
output: { segments: false }
tasks:
  - edit: { shape: car-00, handle: "wheel-front-left:radial", set: { r: -0.5 } }

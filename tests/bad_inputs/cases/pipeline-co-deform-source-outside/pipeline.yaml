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
  - co-deform: { shape: car-09, handle: "wheel-front-left:radial", set: { r: "+20%" } }

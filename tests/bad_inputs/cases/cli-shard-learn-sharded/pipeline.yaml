version: 1
name: p
collection: { generate: cars, count: 4, density: 0.3 }
stages:
  segment: { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
output: { segments: false }
tasks:
  - edit: { shape: car-01, handle: "wheel-front-left:radial", set: { r: "+10%" } }

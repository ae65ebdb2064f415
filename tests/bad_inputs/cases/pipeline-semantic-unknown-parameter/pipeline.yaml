version: 1
name: p
collection: { generate: cars, count: 4 }
stages:
  segment: { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
output: { segments: false }
semantic:
  front-wheel.radius: "wheel-front-left:radial r"
tasks:
  - semantic: { shape: car-01, set: { front-wheel.radios: "+10%" } }

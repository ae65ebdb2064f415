version: 1
name: p
collection: { generate: cars, count: 4 }
stages:
  segment: { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
output: { segments: false }
tasks:
  - edti: { shape: car-00, handle: "body:+x", set: { sx: 0.1 } }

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
  - edit: { shape: car-00, handle: "bodyy:+x", set: { sx: "+5%" } }

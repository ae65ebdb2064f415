version: 1
name: a
collection: &c { generate: cars, count: 3, extra: *c }
stages:
  segment: { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
output: { segments: false }

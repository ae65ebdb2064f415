version: 1
name: p
collection: { generate: cars, count: 4 }
stages:
  segment: { plugin: given-labels, time_limit: -5 }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
output: { segments: false }

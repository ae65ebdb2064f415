version: 1
name: m
collection: { path: models }
stages:
  segment: { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
output: { segments: false }

version: 1
name: m
collection: { path: models }
stages:
  segment: { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster: { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
output: { segments: false }
tasks:
  - edit: { shape: a, handle: "roof:+y", set: { sy: "+5%" } }

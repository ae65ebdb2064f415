# Eight generated cars learned, two wheel edits propagated by lp and deformed by influence: the
# smallest run with every product a report shows (under two seconds). Read by report_test.cpp
# and browser_test.sh.
version: 1
name: tiny
seed: 1
collection: { generate: cars, count: 8, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
  cluster:   { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
  deform:    { plugin: influence }
tasks:
  - edit: { shape: car-01, handle: "wheel-front-left:radial", set: { r: "+20%" } }
  - edit: { shape: car-02, handle: "wheel-front-left:radial", set: { r: "-10%" } }
output: { segments: false }

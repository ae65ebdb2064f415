# HS19 §6 on generated bicycles: the analysis, then semantic parameters (HS19 §3) changed singly
# and combined, and one co-deformation of the collection, propagated by lp and deformed by arap.
# The bindings: the front wheel's radius, the saddle's height (the centre height of its top) and
# the frame's length along z (the extent of its top box face). docs/applications.md.
version: 1
name: hs19-bicycles
seed: 1
collection: { generate: bicycles, count: 16, seed: 1 }
stages:
  segment:     { plugin: given-labels }
  abstract:    { plugin: primitive-fit }
  cluster:     { plugin: constrained-mean-shift }
  propagate:   { plugin: lp }
  propagation: { constraints: ranges }
  deform:      { plugin: arap }
semantic:
  front-wheel.radius: "wheel-front:radial r"
  saddle.height: "saddle:+y ty"
  frame.length: "frame:+y sz"
tasks:
  - semantic: { shape: bicycle-02, set: { front-wheel.radius: "+10%" } }
  - semantic: { shape: bicycle-02, set: { saddle.height: "+0.05" } }
  - semantic: { shape: bicycle-02, set: { front-wheel.radius: "+10%", frame.length: "+8%" } }
  - co-deform: { shape: bicycle-02, handle: "saddle:+y", set: { ty: "+0.03" } }
  - reconstruct: { shape: bicycle-02, segment: saddle }
output: { segments: false }

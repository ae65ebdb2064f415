# The task phase at scale: 40 generated cars, one edit of car-01's body carried to every car
# (co-deform) and each deformed by the fem deformer. Under --mpi, --shard i/N --phase tasks or a
# Slurm script the edits' plans and the deformers' preparation (tetrahedral meshing, stiffness,
# factorisation) are shared out by model; docs/cluster.md measures it with this file.
version: 1
name: cars-co-deform
seed: 1
collection: { generate: cars, count: 40, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
  cluster:   { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
  deform:    { plugin: fem }
tasks:
  - co-deform: { shape: car-01, handle: "body:+y", set: { sz: "+10%" } }
output:
  segments: false
  format: obj

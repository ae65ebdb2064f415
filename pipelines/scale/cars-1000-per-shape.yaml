# The per-shape part of cars-1000.yaml alone (segment, abstract): what --shard, --mpi and Slurm
# arrays distribute. docs/cluster.md measures its speed-up over MPI ranks with this file.
version: 1
name: cars-1000-per-shape
seed: 1
collection: { generate: cars, count: 1000, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
output:
  segments: false
  format: obj

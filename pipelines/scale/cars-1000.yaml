# Scale-out (docs/cluster.md): 1,000 generated cars through the analysis (segment, abstract,
# cluster, learn). The per-shape stages shard over processes:
#   cohandle run pipelines/scale/cars-1000.yaml --shard 0/4 --cache /shared/cache   (one of four)
#   mpirun -np 4 cohandle run pipelines/scale/cars-1000.yaml --mpi --cache /shared/cache
#   cohandle run pipelines/scale/cars-1000.yaml --emit-slurm slurm/ --cache /shared/cache --shards 50
version: 1
name: cars-1000
seed: 1
collection: { generate: cars, count: 1000, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
  cluster:   { plugin: constrained-mean-shift }
output:
  segments: false
  format: obj
